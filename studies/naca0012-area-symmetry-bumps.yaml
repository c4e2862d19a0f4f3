# NACA 0012 at Mach 0.85, alpha 0 (inviscid) with the area and symmetry constraints together (Eq. 26), Fig. 21,
# in the flagship's design space and verified by OpenFOAM on coarse and on default (the outlines re-meshed).
# The paper's own version is naca0012-area-symmetry.yaml (the NACA-trained latent code, not verified).
# Design space and surrogate as the flagship's (naca0012-bounding.yaml): the broad auto-decoder's latent code
# plus 20 Hicks-Henne surface modes, exactly NACA 0012 at the start, and the last fine-tuned GCNN of the
# bounding SBO loop (sbo-tr-naca0012-bounding-bumps.yaml). Adam runs from NACA 0012 and from that loop's
# incumbent (it contains NACA 0012, so it satisfies this study's constraints where they ask for no less
# thickness or area), kept within the loop's last trust radius of it, where the surrogate was checked by CFD.
# The runs go into runs/verify-naca0012.sqlite (add_runs), so the studies that share the initial NACA 0012
# run it once per template.
#   .venv/bin/python benchmarks/studies.py naca0012-area-symmetry-bumps
name: naca0012-area-symmetry-bumps
initial: naca:0012
points: 200
representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-bounding-bumps/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: area, weight: 10000.0, params: {ratio: 1.0}}
  - {name: symmetry, weight: 10000.0}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-bounding-bumps/incumbent_z.npy, region: 0.00075}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}, templates: [default],
         store: runs/verify-naca0012.sqlite, add_runs: true}
out: runs/studies/naca0012-area-symmetry-bumps
seed: 0
