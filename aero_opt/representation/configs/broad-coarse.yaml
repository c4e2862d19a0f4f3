# Auto-decoder trained on broad shapes on the `coarse` template, the template studies decode on: the shapes of
# broad.yaml (the 1,000 NACA 4/5-digit profiles, the UIUC database less its 50 test airfoils, 2,000 smooth
# variants), less 40 UIUC validation airfoils (aero_opt.airfoils.dataset.uiuc_validation_airfoils) that
# settings are chosen on, never the test list.
# Why these settings (pilots on 1,000 of these shapes, 6 epochs, scored on 16 held-out UIUC airfoils):
# - coarse, not default: an epoch costs 0.09 s a shape on one core against 0.18 s, and studies decode here.
# - hidden 64, not 128: 128 lowered the training L_dist by 22 % (1.08e-4 against 1.39e-4) and the median
#   max surface error from 5.3e-3 to 4.8e-3 c, but costs 2.3x per epoch and 2.5x per encode (17 s against
#   7 s for 400 steps); the loss was still falling by 30 % an epoch, so epochs buy more than width.
# - 40 epochs (broad.yaml: 20): broad.pt underfits its own training shapes (mean error of a training code
#   1e-3 c, 3-5e-4 c re-encoded), and each code moves only once an epoch.
# - lr_codes 0.01: 0.05 raised the pilot's final L_dist from 1.39e-4 to 3.5e-4.
# Train (resumable from OUT/latest.pt; about 5,060 shapes, epochs of about 7-8 min on one core):
#   aero-opt train aero_opt/representation/configs/broad-coarse.yaml --out runs/train-broad-coarse
template: coarse
latent_dim: 256
hidden: 64
layers: 4
n_train: 1000
n_test: 100
uiuc: -1
perturbed: 2000
uiuc_validation: 40
n_points: 600
epochs: 40
batch_size: 5
lr_net: 0.0005
lr_codes: 0.01
code_init_std: 0.1
w_dist: 3000.0
w_reg: 10.0
w_dec: 0.001
w_z: 0.0001
use_reg: true
seed: 0
device: auto
lr_final_ratio: 0.05
threads: 1
