"""Code generation: lowering (IR tree → C tree) and printing (C tree → text),
with OpenCL (and later GLSL) as thin targets over one C-family printer."""
