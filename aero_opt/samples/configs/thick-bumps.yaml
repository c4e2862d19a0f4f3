# Thick airfoils and their bounded (thickened) variants for the GCNN's dataset. The bounding batch
# (studies/batch-bounding.yaml) makes each airfoil contain its own outline, so its designs of the 18-24 %
# airfoils are thicker still, with Cd 0.14-0.31; the store holds few such shapes (30 of its 212 settled samples above
# Cd 0.15), and the surrogate report's coverage table puts its largest errors on shapes 0.016-0.021 c from
# any training shape (benchmarks/results/surrogate_accuracy_coarse/report.md). This adds the NACA 4-digit
# profiles of 18 and 21 % at camber 0, 2 and 4 %, the bounding batch's thick NACA airfoils, and two bump
# variants of each (one or two outward bumps up to 0.03 c centred at 0.5-0.95 c, the batch's own bump starts).
# Same template, conditions and stop rule as default.yaml; restartable (finished samples are skipped):
#   aero-opt cfd-dataset aero_opt/samples/configs/thick-bumps.yaml
db: data/cfd-dataset.sqlite
specs: [naca:0018, naca:2418, naca:4418, naca:0021, naca:2421, naca:4421, naca:34018, naca:35021, naca:42020]
bumps: {count: 2, height: 0.03, centres: [0.5, 0.95]}
template: coarse
points: 200
case: euler
conditions: {mach: 0.85, alpha: 0.0}
# The dataset's rule (aero_opt/samples/configs/default.yaml).
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}
warm_start: true
workers: 1
seed: 2
