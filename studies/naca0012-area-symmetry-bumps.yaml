# NACA 0012 at Mach 0.85, alpha 0 (inviscid) with the area and symmetry constraints together (Eq. 26), Fig. 21,
# in the flagship's design space and verified by OpenFOAM on coarse and on default (the outlines re-meshed).
# The paper's own version is naca0012-area-symmetry.yaml (the NACA-trained latent code, not verified).
# It goes on from what its trust-region SBO loop found (sbo-tr-naca0012-area-symmetry.yaml, `.venv/bin/python
# benchmarks/sbo.py sbo-tr-naca0012-area-symmetry`, hours of CFD), as the flagship goes on from its own: the same
# design space (the broad auto-decoder's latent code plus 20 Hicks-Henne surface modes, exactly NACA 0012
# at the start), the loop's last fine-tuned GCNN as the surrogate, and the loop's incumbent taken as it
# is (starts.region 0) and alone (starts.initial false: the surrogate's own optimum from NACA 0012 lies where
# the loop's data do not reach), so this study re-meshes and verifies the loop's optimum on coarse and default.
# The runs go into runs/verify-naca0012.sqlite (add_runs), so the studies that share the initial NACA 0012
# run it once per template.
#   .venv/bin/python benchmarks/studies.py naca0012-area-symmetry-bumps
name: naca0012-area-symmetry-bumps
initial: naca:0012
points: 200
representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-area-symmetry/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: area, weight: 10000.0, params: {ratio: 1.0}}
  - {name: symmetry, weight: 10000.0}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-area-symmetry/incumbent_z.npy, region: 0, initial: false}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}, templates: [default],
         store: runs/verify-naca0012.sqlite, add_runs: true}
out: runs/studies/naca0012-area-symmetry-bumps
seed: 0
