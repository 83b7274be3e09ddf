"""The source layer: reading shader files and the GLSL preprocessor, the first step of
source → preprocessor → AST → IR.  What the parser reads is :class:`Preprocessed` text, whose
positions map back to the files the user wrote (through includes and macro expansions)."""

from clbl.source.files import MAX_SOURCE_BYTES, SourceFile, read_source
from clbl.source.preprocess import Preprocessed, PreprocessOptions, Version, preprocess

__all__ = ["MAX_SOURCE_BYTES", "PreprocessOptions", "Preprocessed", "SourceFile", "Version",
           "preprocess", "read_source"]
