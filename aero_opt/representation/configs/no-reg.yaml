# Ablation (Table 2 models #1/#2): the default config without L_reg. Paper Sec. III.D settings except where noted:
# - w_reg 10 (paper 1e3): our K drops the finite-difference constant c(eps) (see kmatrix.py), and with
#   1e3 the wall-layer strain dominated so the surface barely moved in 120 steps (measured: L_dist
#   1.13e-3 vs 5.1e-4 with 10 on 50 airfoils, 12 epochs); the exact energy solve restores mesh quality.
# - lr_codes 1e-2 and code_init_std 0.1 (paper 1e-3, small): each code gets only 20 updates in 20 epochs.
# Reproduce the shipped weights: aero-opt train aero_opt/representation/configs/default.yaml --out runs/train-default
template: default
latent_dim: 256
hidden: 64
layers: 4
n_train: 1000
n_test: 100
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
use_reg: false
seed: 0
device: auto
lr_final_ratio: 0.05  # as default.yaml
threads: 1  # leaves the second core to OpenFOAM
