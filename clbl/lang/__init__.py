"""The shader language: a GLSL subset (grammar, AST, parser, type checker, errors)."""

from clbl.source.errors import ShaderError, Span
from clbl.lang.parser import parse, parse_file

__all__ = ["ShaderError", "Span", "parse", "parse_file"]
