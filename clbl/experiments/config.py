"""Experiment and sweep configs: YAML files validated by pydantic models.

The pieces: :mod:`clbl.experiments.schema` (the models and their checks),
:mod:`clbl.experiments.loading` (YAML read with positions, so every failure is a
:class:`ConfigError` at the file, dotted key and line) and :mod:`clbl.experiments.expansion`
(a sweep's jobs).  This module is their public face.
"""

from clbl.experiments.expansion import expand
from clbl.experiments.loading import experiment_from_dict, load_config, load_experiment, load_sweep
from clbl.experiments.schema import (MAX_JOBS, OBJECTIVES, ConfigError, ExperimentConfig,
                                     MotionConfig, OutputConfig, ProtocolConfig, SceneConfig,
                                     SearchConfig, SweepConfig, job_count)

__all__ = ["ConfigError", "ExperimentConfig", "MotionConfig", "OBJECTIVES", "OutputConfig",
           "ProtocolConfig", "SceneConfig", "SearchConfig", "SweepConfig", "expand",
           "experiment_from_dict", "job_count", "load_config", "load_experiment", "load_sweep",
           "MAX_JOBS"]
