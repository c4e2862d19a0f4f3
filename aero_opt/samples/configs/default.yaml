# The GCNN surrogate's CFD dataset (paper Sec. IV.D: inviscid Euler, Mach 0.85, alpha 0).
# Each airfoil is encoded by the shipped auto-decoder from 200 random surface points, decoded on
# the `coarse` template (12,980 cells, farfield 100 c, 160 surface vertices; the decoder trained on `default` decodes
# on it without retraining, Eq. 19), and simulated with rhoCentralFoam from the template's converged
# solution. Build or grow it (restartable; finished samples are skipped):
#   aero-opt cfd-dataset aero_opt/samples/configs/default.yaml
db: data/cfd-dataset.sqlite
naca_train: 200     # the first 200 of the auto-decoder's 1,000 NACA training profiles
uiuc: 300           # a seeded draw of UIUC airfoils, the 50 UIUC test airfoils left out
template: coarse
points: 200
case: euler
conditions: {mach: 0.85, alpha: 0.0}
# Warm-started runs stop once Cd varied < 1 % over the last 9,000 iterations and the window's mean moved
# < 0.2 % between its halves, or once the final Cd is projected to 0.1 % (trend_tol: the fixed points of
# the last two 9,000-iteration windows agree; Cd is the projection); a limit cycle (mean still, amplitude
# steady, band wide) stops from 40,000 iterations on as `oscillating` (its mean and band are kept; training
# leaves it out). The rule is chosen by benchmarks/stop_rules.py on replayed 100,000-iteration runs.
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}
warm_start: true
workers: 2
seed: 0
