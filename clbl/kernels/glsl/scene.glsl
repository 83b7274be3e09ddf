/* clbl's scene in GLSL: the ground plane z = 0 under clbl's pinhole camera,
 * texture coordinates and the analytic footprint at a pixel.  Mirrors
 * clbl/kernels/scene.cl (and clbl/scene/camera.py) term for term, so a GL
 * render of an exported shader can be compared with the OpenCL render.
 * clbl_cam holds camera_params() (32 floats); pixel coordinates are clbl's:
 * x right, y down, pixel centres at i + 0.5. */
#ifndef CLBL_SCENE_GLSL
#define CLBL_SCENE_GLSL

uniform float clbl_cam[32];

vec3 clbl_ray(vec2 p)
{
    float a = (p.x - 0.5 * clbl_cam[13]) * clbl_cam[12];
    float b = (0.5 * clbl_cam[14] - p.y) * clbl_cam[12];
    vec3 d;
    d.x = clbl_cam[3] + a * clbl_cam[6] + b * clbl_cam[9];
    d.y = clbl_cam[4] + a * clbl_cam[7] + b * clbl_cam[10];
    d.z = (p.y - clbl_cam[24]) * clbl_cam[25];  /* accurate near the horizon */
    return d;
}

vec2 clbl_to_uv(vec2 q)
{
    float co = clbl_cam[16], si = clbl_cam[17], sc = clbl_cam[15];
    return sc * vec2(co * q.x - si * q.y, si * q.x + co * q.y);
}

/* uv and position at pixel p; false where the ray misses the plane (sky). */
bool clbl_scene(vec2 p, out vec2 uv, out vec3 position)
{
    vec3 d = clbl_ray(p);
    bool hit = d.z < 0.0;
    float dz = hit ? d.z : -1.0;
    float t = -clbl_cam[2] / dz;
    vec2 q = vec2(clbl_cam[0] + t * d.x, clbl_cam[1] + t * d.y);
    uv = hit ? clbl_to_uv(q) + vec2(clbl_cam[18], clbl_cam[19]) : vec2(0.0);
    position = hit ? vec3(q, 0.0) : vec3(0.0);
    return hit;
}

/* (sigma_s, sigma_t) = sigma_px * |rows of the analytic Jacobian d(s,t)/d(x,y)|, the
 * filter's y extent scaled by ky. */
vec2 clbl_footprint_y(vec2 p, float sigma_px, float ky)
{
    vec3 d = clbl_ray(p);
    bool hit = d.z < 0.0;
    float dz = hit ? d.z : -1.0;
    float k = clbl_cam[12], height = clbl_cam[2];
    float t = -height / dz;
    vec2 js, jt;
    for (int q = 0; q < 2; ++q) {
        int base = q == 0 ? 6 : 9;
        float sgn = q == 0 ? k : -k;
        vec3 dd = sgn * vec3(clbl_cam[base], clbl_cam[base + 1], clbl_cam[base + 2]);
        float dt = height * dd.z / (dz * dz);
        vec2 j = clbl_to_uv(vec2(dt * d.x + t * dd.x, dt * d.y + t * dd.y));
        js[q] = j.x;
        jt[q] = j.y;
        if (q == 1) {
            js[q] *= ky;
            jt[q] *= ky;
        }
    }
    return hit ? sigma_px * vec2(length(js), length(jt)) : vec2(0.0);
}

vec2 clbl_footprint(vec2 p, float sigma_px) { return clbl_footprint_y(p, sigma_px, 1.0); }

#endif /* CLBL_SCENE_GLSL */
