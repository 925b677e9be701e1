"""Ontogeny's code generator: controller.json to allocation-free C through CasADi."""
