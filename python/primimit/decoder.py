"""The decoder: one dynamic programme over the descriptions' states (``mode="decoder"``).

The public path of these names; the code is in ``primimit/classification/decoder.py``.
"""

from .classification.decoder import (
    DecoderConfig,
    DecoderOutput,
    decoder_model,
    run_decoder,
)

__all__ = [
    "DecoderConfig",
    "DecoderOutput",
    "decoder_model",
    "run_decoder",
]
