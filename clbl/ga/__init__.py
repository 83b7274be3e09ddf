"""The search: a genetic algorithm over which candidate nodes to band-limit,
and Nelder–Mead fitting of their footprint widths, evaluated in batch."""
