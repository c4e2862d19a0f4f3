"""The latent mesh representation: interface, K matrix, losses, auto-decoder, AM layer, training, encoding."""

import warnings

# torch's CSR tensors work here (and are about 15x faster than COO); its "beta" notice is noise to users
warnings.filterwarnings("ignore", message="Sparse CSR tensor support is in beta")

from aero_opt.representation.autodecoder import AutoDecoder, EncodeSettings
from aero_opt.representation.interface import Encoding, MeshRepresentation
from aero_opt.representation.kmatrix import build_k_matrix
from aero_opt.representation.registry import DEFAULT_MODEL, load_representation, register_representation
from aero_opt.representation.training import TrainConfig, train

__all__ = ["DEFAULT_MODEL", "AutoDecoder", "EncodeSettings", "Encoding", "MeshRepresentation", "TrainConfig",
           "build_k_matrix", "load_representation", "register_representation", "train"]  # fmt: skip
