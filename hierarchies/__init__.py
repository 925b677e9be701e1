"""Ontogeny's trainer: developmental hierarchies of NEAT control modules (Hagnaars 2014)."""

__version__ = "0.1.0"
