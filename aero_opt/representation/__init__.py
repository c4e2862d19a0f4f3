"""The latent mesh representation: interface, K matrix, losses, auto-decoder, AM layer, training, encoding."""

from aero_opt.representation.autodecoder import AutoDecoder, EncodeSettings
from aero_opt.representation.interface import Encoding, MeshRepresentation
from aero_opt.representation.kmatrix import build_k_matrix
from aero_opt.representation.training import TrainConfig, train

__all__ = ["AutoDecoder", "EncodeSettings", "Encoding", "MeshRepresentation", "TrainConfig", "build_k_matrix", "train"]
