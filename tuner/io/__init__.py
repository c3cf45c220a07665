"""Recordings in and out, judged at the door."""
from .recording import Recording

__all__ = ["Recording"]
