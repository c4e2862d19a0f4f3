# 25 NACA test profiles and 25 UIUC test airfoils, each optimised without constraints and verified
# with OpenFOAM before and after (paper Fig. 18). About 100 Euler runs: hours on 2 cores.
name: batch-50
initial:
  - naca:35021
  - naca:45117
  - naca:34018
  - naca:1716
  - naca:21010
  - naca:5715
  - naca:8518
  - naca:9323
  - naca:44109
  - naca:4114
  - naca:1323
  - naca:24009
  - naca:33014
  - naca:6720
  - naca:8813
  - naca:32119
  - naca:31024
  - naca:4313
  - naca:42020
  - naca:9912
  - naca:8716
  - naca:5115
  - naca:8819
  - naca:14120
  - naca:7213
  - uiuc:ag03
  - uiuc:ag08
  - uiuc:ag10
  - uiuc:ag12
  - uiuc:ag14
  - uiuc:ag17
  - uiuc:ag19
  - uiuc:ag24
  - uiuc:ag26
  - uiuc:ag34
  - uiuc:rg12
  - uiuc:rg14
  - uiuc:rg149
  - uiuc:rg15
  - uiuc:e168
  - uiuc:e180
  - uiuc:e193
  - uiuc:e210
  - uiuc:e221
  - uiuc:e325
  - uiuc:e374
  - uiuc:e395
  - uiuc:e472
  - uiuc:e562
  - uiuc:clarky
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: surrogates/gcnn/weights/gcnn-180.pt}}   # the results in benchmarks/ came from it
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints: []
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
verify: {solver: openfoam, store: data/cfd-dataset.sqlite}   # runs reused from the shipped dataset (read only; add_runs: true would add new ones)
out: runs/studies/batch-50
seed: 0
