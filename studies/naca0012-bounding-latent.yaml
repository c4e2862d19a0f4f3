# ADODG benchmark case 1 (NACA 0012, Mach 0.85, alpha 0, inviscid, thickness no less than the initial
# everywhere: the bounding constraint, Eq. 23) in the paper's design space: the latent code of the
# NACA-trained auto-decoder alone, the shipped GCNN, Adam. The optimised and the initial meshes are
# verified with OpenFOAM. The flagship (naca0012-bounding.yaml) goes further: it continues from the
# trust-region SBO loop's result on the broad latent code plus surface modes. The SBO YAMLs
# sbo-naca0012-bounding.yaml, sbo-tr-naca0012-bounding.yaml and sbo.yaml run this study's design space.
# Multi-start: besides the encoded NACA 0012, Adam also starts from 12 thickened variants of it (one
# or two Hicks-Henne bumps up to 0.03 c, centred at 0.5-0.95 c, encoded and projected into the
# bounding constraint's feasible set); the best feasible optimum wins. From NACA 0012 alone, 300 Adam
# steps along the active bounding constraint reach only a few per cent (aero_opt/study/starts.py).
name: naca0012-bounding-latent
initial: naca:0012
points: 200
representation: {model: default, template: coarse}
surrogate: {name: gcnn, options: {checkpoint: default}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {doe: bumps, samples: 12, height: 0.03, centres: [0.5, 0.95]}
verify: {solver: openfoam}
out: runs/studies/naca0012-bounding-latent
seed: 0
