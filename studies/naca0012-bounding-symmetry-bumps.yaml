# ADODG case 1 (NACA 0012, Mach 0.85, alpha 0, inviscid, the shape must contain NACA 0012: bounding, Eq. 23,
# contain: true) with both sides mirrored as well (symmetry, as in Eq. 26): at alpha 0 the case is symmetric, and
# the symmetric area study's loop (sbo-tr-naca0012-area-symmetry.yaml) went three times faster than the
# asymmetric bounding loop, whose shapes can take either of two flow solutions. The flagship's design space (the
# broad auto-decoder's latent code plus 20 Hicks-Henne surface modes, exactly NACA 0012 at the start) and the
# area + symmetry loop's last fine-tuned GCNN. Its own SBO loop is sbo-tr-naca0012-bounding-symmetry.yaml.
#   aero-opt run studies/naca0012-bounding-symmetry-bumps.yaml
name: naca0012-bounding-symmetry-bumps
initial: naca:0012
points: 200
representation: {model: broad, template: coarse, bumps: {count: 10, centres: [0.05, 0.95], scale: 0.02}}
surrogate: {name: gcnn, options: {checkpoint: benchmarks/results/sbo/sbo-tr-naca0012-area-symmetry/surrogate.pt}}
conditions: {mach: 0.85, alpha: 0.0}
objective: cd
constraints:
  - {name: bounding, weight: 1000000.0, mode: auto, params: {contain: true}}
  - {name: symmetry, weight: 10000.0}
optimizer: {algorithm: adam, max_iter: 300, lr: 0.005}
verify: {solver: openfoam, controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}, templates: [default],
         store: runs/verify-naca0012.sqlite, add_runs: true}
out: runs/studies/naca0012-bounding-symmetry-bumps
seed: 0
