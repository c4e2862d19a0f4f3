# The GCNN surrogate's CFD dataset (paper Sec. IV.D: inviscid Euler, Mach 0.85, alpha 0).
# Each airfoil is encoded by the shipped auto-decoder from 200 random surface points, decoded on
# the `coarse` template (9,680 cells, 160 surface vertices; the decoder trained on `default` decodes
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
controls: {min_iter: 9000}   # warm-started runs: stop once Cd varied < 1 % over the last 9,000 iterations
warm_start: true
workers: 2
seed: 0
