"""GLSL export of band-limited shaders for engines: a library file, ready
fragment shaders (GLSL 330 core, GLSL ES 300 / WebGL2), a Shadertoy image
shader, validation with glslangValidator, and headless rendering in OpenGL."""
