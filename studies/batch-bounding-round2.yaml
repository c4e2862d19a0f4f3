# The bounding batch's second SBO round: the same 20 airfoils, design space, constraint, starts and optimiser
# as studies/batch-bounding.yaml, with the GCNN fine-tuned on the coarse template's CFD dataset, which holds
# the first round's OpenFOAM runs of every one of these airfoils and its optimum (surrogates/gcnn/configs/
# coarse.yaml; the shipped networks put the first round's UIUC optima at Cd 0.0001-0.006, OpenFOAM at
# 0.024-0.026). The new surrogate gives a new settings stamp: no first-round optimisation is resumed, and the
# initial airfoils' runs are read from the same store (the same surfaces). 20 Euler runs plus 100 Adam runs.
name: batch-bounding-round2
initial:
  - naca:35021
  - naca:34018
  - naca:21010
  - naca:8518
  - naca:44109
  - naca:1323
  - naca:33014
  - naca:8813
  - naca:31024
  - naca:42020
  - uiuc:ag03
  - uiuc:ag10
  - uiuc:ag14
  - uiuc:ag19
  - uiuc:ag26
  - uiuc:rg12
  - uiuc:rg149
  - uiuc:e168
  - uiuc:e193
  - uiuc:e221
points: 200
representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}
surrogate: {name: gcnn, options: {checkpoint: surrogates/gcnn/weights/coarse.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {doe: bumps, samples: 4, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam, store: data/batch-bounding.sqlite, add_runs: true, controls: {drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/batch-bounding-round2
seed: 0
