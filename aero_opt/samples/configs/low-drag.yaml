# Low-drag shapes for the GCNN's dataset: where drag-minimised designs end (Cd < 0.01) and the surrogate has
# seen least. At Mach 0.85, alpha 0, wave drag grows with thickness and camber (in the store: the UIUC and NACA
# airfoils below 9 % thickness and 1.3 % camber have Cd 0.0017-0.0081; cambered ones of the same thickness
# 0.03-0.17), so this draws 40 UIUC airfoils within those limits (149 of the pool meet them) and adds the thin
# NACA profiles between NACA 0008 (Cd 0.0077) and 0012 (0.0486), the thickness range of designs bounded by
# NACA 0012. Same template, conditions and stop rule as default.yaml; restartable (finished samples are skipped):
#   aero-opt cfd-dataset aero_opt/samples/configs/low-drag.yaml
db: data/cfd-dataset.sqlite
uiuc: 40
uiuc_where: {max_thickness: 0.09, max_camber: 0.013}
specs: [naca:0006, naca:0007, naca:0009, naca:0010, naca:1407, naca:1409, naca:1410]
template: coarse
points: 200
case: euler
conditions: {mach: 0.85, alpha: 0.0}
# The dataset's rule (aero_opt/samples/configs/default.yaml).
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000, trend_tol: 0.001}
warm_start: true
workers: 1
seed: 1
