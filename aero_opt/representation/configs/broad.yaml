# Auto-decoder trained on broad shapes (issue: a latent space that reaches beyond NACA): the 1,000 NACA
# 4/5-digit profiles of the shipped config, every UIUC airfoil of the aerosandbox database except the 50
# test airfoils (aero_opt.airfoils.dataset.UIUC_TEST_AIRFOILS, never trained on), and 2,000 smooth variants
# (Hicks-Henne bumps, thickness x 0.8-1.3, aft loading; a quarter of them of NACA 0012) so that thicker-aft,
# flatter-topped designs near NACA 0012 lie in the latent space. Otherwise the shipped config's settings.
# Train (resumable from OUT/latest.pt; about 5,100 shapes, 20 epochs of 10-25 min on this 2-core machine):
#   aero-opt train aero_opt/representation/configs/broad.yaml --out runs/train-broad
# The shipped aero_opt/representation/weights/broad.pt (`representation: {model: broad}`) is that command's
# model.pt; its record (history.jsonl, config.yaml) is in data/train-broad/.
template: default
latent_dim: 256
hidden: 64
layers: 4
n_train: 1000
n_test: 100
uiuc: -1
perturbed: 2000
n_points: 600
epochs: 20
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
