# The flagship's design space and optimiser on airfoils nobody tuned them for: 10 NACA and 10 UIUC test
# airfoils of batch-50 (every other one of each family), each made to contain its own initial outline
# (bounding, each vertex on its own side, contain: true) over the broad latent code plus 20 Hicks-Henne
# surface modes, Adam from the airfoil itself and 4 thickened feasible variants, the shipped GCNN (the
# flagship's fine-tuned one learned NACA 0012's neighbourhood only), verified with OpenFOAM before and after.
# 40 Euler runs (a mean of 784 s each over the first 25, two side by side) plus 100 Adam runs: about 5 h on 2
# cores. Every finished run is added to data/batch-bounding.sqlite (add_runs) with each airfoil's
# optimisation, and the store is committed, so the batch resumes across machines from it (float32 Adam is not
# bit-reproducible across machines: the optimisation is not redone).
name: batch-bounding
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
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {doe: bumps, samples: 4, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam, store: data/batch-bounding.sqlite, add_runs: true, controls: {drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/batch-bounding
seed: 0
