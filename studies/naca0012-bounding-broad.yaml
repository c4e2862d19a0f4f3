# ADODG case 1 (bounding constraint) on the auto-decoder trained on broad shapes
# (`representation: {model: broad}`: NACA, the UIUC database less its 50 test airfoils, and smooth thickened
# variants; aero_opt/representation/configs/broad.yaml). Everything else is naca0012-bounding-latent.yaml's: the two
# files differ in the model, so their summaries compare the two latent spaces on the same problem.
#   aero-opt run studies/naca0012-bounding-broad.yaml
name: naca0012-bounding-broad
initial: naca:0012
points: 200
representation: {model: broad, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam}
out: runs/studies/naca0012-bounding-broad
seed: 0
