# ADODG case 1 (bounding constraint) on a design space that reaches past the latent one: the
# broad auto-decoder's code plus 20 Hicks-Henne bump modes (10 per side, centres 0.05-0.95 x/c, the
# classical parameterisation of this case's published optima) added to the surface and carried into the
# mesh by the exact energy solve. At zero coefficients the design is the true NACA 0012; the bounding
# constraint is measured against it. Everything else is naca0012-bounding-broad.yaml's.
#   aero-opt run studies/naca0012-bounding-bumps.yaml
name: naca0012-bounding-bumps
initial: naca:0012
points: 200
representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam}
out: runs/studies/naca0012-bounding-bumps
seed: 0
