# The flagship study (make run): ADODG benchmark case 1, NACA 0012 drag at Mach 0.85, alpha 0, inviscid,
# thickness no less than the initial everywhere (the bounding constraint, Eq. 23, with contain: true: the
# optimum holds the whole true NACA 0012 outline, not only its vertices). The optimised and the initial
# meshes are verified with OpenFOAM.
# It goes on from what trust-region SBO loops found from NACA 0012 (hours of CFD), each from the one before:
# studies/sbo-tr-naca0012-bounding-bumps.yaml (the broad auto-decoder's latent code plus 20 Hicks-Henne
# surface modes, from NACA 0012 alone; `.venv/bin/python benchmarks/sbo.py sbo-tr-naca0012-bounding-bumps`),
# studies/sbo-tr-naca0012-bounding-edge-bumps.yaml (three narrow bumps per side at each edge stacked on it),
# studies/sbo-tr-naca0012-bounding-symmetric.yaml (the same space made symmetric: representation.symmetric,
# every design the mean of its sides mirrored, as the flow at alpha 0 is) and its continuation with the region
# restarted, studies/sbo-tr-naca0012-bounding-symmetric-restart.yaml. This study's design space is theirs, its
# surrogate the last loop's last fine-tuned GCNN, and that loop's incumbent is a start beside NACA 0012
# itself: Adam optimises from NACA 0012, the incumbent is taken as it is (starts.region 0); the better of the
# two by the surrogate wins.
# The paper's own design space (the NACA-trained latent code alone, the shipped GCNN, 13 starts) is
# naca0012-bounding-latent.yaml. Swap Adam for nlopt MMA with one line: see naca0012-bounding-mma.yaml.
name: naca0012-bounding
initial: naca:0012
points: 200
representation:
  model: broad
  template: coarse
  symmetric: true
  bumps:
    - {count: 10, centres: [0.05, 0.95], scale: 0.02}
    - {count: 3, centres: [0.005, 0.03], scale: 0.01}
    - {count: 3, centres: [0.96, 0.99], scale: 0.01}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric-restart/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
starts: {from: benchmarks/results/sbo/sbo-tr-naca0012-bounding-symmetric-restart/incumbent_z.npy, region: 0}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}}
out: runs/studies/naca0012-bounding
seed: 0
