"""Prescribed performance (paper Sec. II): performance functions ρ(t) and transformations T."""

from .envelope import Envelope
from .envelope_set import EnvelopeSet

__all__ = ["Envelope", "EnvelopeSet"]
