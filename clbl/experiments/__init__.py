"""Experiments: the config schema (``config``: YAML experiments and sweeps validated
against clbl's own registries), running one experiment (``run``), sweeps of many, and
their reports.  Data flows config -> run -> metrics -> report."""
