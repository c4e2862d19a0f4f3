# The batch-50 study's optimised shapes (paper Sec. IV.E: 50 airfoils, their drag-minimised latent codes, first
# simulated on the 20 c template, where 43 of 58 hit the 60,000-iteration cap) run again on `coarse`
# (farfield 100 c) with the dataset's stop rule, into the GCNN's dataset: the low-drag shapes (Cd < 0.01) where
# drag-minimised designs end and the surrogate has seen least. Each is decoded from its stored latent code
# (AM layer), lowest stored Cd first; restartable (finished samples are skipped):
#   aero-opt cfd-dataset aero_opt/samples/configs/batch-50-optima.yaml
db: data/cfd-dataset.sqlite
latents_from: {db: data/cfd-dataset-r20.sqlite, source: study-batch-50, spec: "*@batch-50-optimized*"}
template: coarse
case: euler
conditions: {mach: 0.85, alpha: 0.0}
# The dataset's rule (aero_opt/samples/configs/default.yaml).
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}
warm_start: true
workers: 1
seed: 0
