"""The expression DAG shaders are elaborated into: one pure expression for the
shader's output, with helper calls inlined, loops unrolled and conditionals
turned into selects.  Band-limiting and code generation work on this form."""
