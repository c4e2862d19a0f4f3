# Trust-region SBO for ADODG case 1 on the broad latent code plus 20 Hicks-Henne bump modes
# (studies/naca0012-bounding-bumps.yaml): the region, the design of experiments and the stop rule are those
# of sbo-tr-naca0012-bounding-broad.yaml, so the two rounds.md files compare the design spaces (latent only,
# latent + bumps) on the same problem. The bumps draw the aft thickening the latent space does not hold.
# explore: extrapolate (rounds 8-11; rounds 1-7 simulated the optimistic bound's optimum instead): when
# the surrogate's optimum stops short of the region's edge, the second candidate continues its step to the
# edge, because on short steps this loop's CFD improved more than the surrogate predicted (rho 1.2-3.7).
# explore: bound again from round 12 on: counting limit cycles, the optimistic bound's candidate gave the
# round's best shape in rounds 4, 6, 7 and 9, the extrapolated one in round 8 only (round 11's was 104
# counts worse than the incumbent).
# oscillating: true (from round 11 on): limit cycles count at their mean Cd (bands +-1.4e-4 to 2.5e-4 in
# rounds 5-10, a tenth of the steps between incumbents); rounds 6, 7 and 10's best shapes were limit cycles
# the loop had thrown away, and the surrogate never trained on them.
#   aero-opt sbo studies/sbo-tr-naca0012-bounding-bumps.yaml   (resumable; runs/sbo-tr-naca0012-bounding-bumps/rounds.md, rounds.png)
name: sbo-tr-naca0012-bounding-bumps
study: studies/naca0012-bounding-bumps.yaml
dataset: data/cfd-dataset.sqlite
surrogate_config: surrogates/gcnn/configs/finetune.yaml
strategy: trust_region
trust_region: {radius: 0.006, min_radius: 0.0005, max_radius: 0.03, candidates: 2, kappa: 2.0, explore: bound, oscillating: true}
initial: [naca:0012]
doe: bumps
doe_samples: 4
doe_height: 0.03
doe_centres: [0.5, 0.95]
rounds: 16
controls: {min_iter: 9000, drift_tol: 0.002, cycle_after: 40000}
workers: 2
out: runs/sbo-tr-naca0012-bounding-bumps
