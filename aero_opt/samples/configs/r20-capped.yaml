# The airfoils of the GCNN's dataset whose runs on the 20 c template (data/cfd-dataset-r20.sqlite) hit the
# 60,000-iteration cap, other than batch-50's (batch-50-optima.yaml), run first on `coarse` (farfield 100 c)
# with the dataset's stop rule. Encoded and simulated exactly as default.yaml does (same points, seed, rule and
# store), so each is the sample default.yaml would make, and default.yaml skips it later:
#   aero-opt cfd-dataset aero_opt/samples/configs/r20-capped.yaml
db: data/cfd-dataset.sqlite
specs: [naca:1806, uiuc:m1, uiuc:ht33, naca:0008, uiuc:sc20606, uiuc:sc20406, uiuc:hq09]
template: coarse
points: 200
case: euler
conditions: {mach: 0.85, alpha: 0.0}
# The dataset's rule (aero_opt/samples/configs/default.yaml).
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}
warm_start: true
workers: 1
seed: 0
