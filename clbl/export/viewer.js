// clbl's live viewer: the original shader (one sample per pixel) and the band-limited one,
// side by side on clbl's receding plane (or its sphere or hyperboloid), in WebGL2.  Drag to turn and tilt the camera, scroll to
// move over the plane (shift+scroll: up and down).  clbl.export.viewer fills in CLBL_VIEWER.
"use strict";

const status = { ready: false, compiled: {}, errors: [] };
window.clblStatus = status;

function report(message) {
  status.errors.push(message);
  console.error(message);
  const el = document.getElementById("status");
  if (el) el.textContent = "error: " + status.errors.join("\n");
}
window.addEventListener("error", (e) => report(String(e.message)));

// clbl.scene.camera.camera_params, for the viewer's camera (same layout: the slots of
// clbl.scene.camera.CAMERA_LAYOUT, as clbl.scene.header gives them)
const S = CLBL_VIEWER.scene.slots;
function cameraParams(c, width, height) {
  const out = new Float32Array(CLBL_VIEWER.scene.stride);
  const p = (c.pitch_deg * Math.PI) / 180;
  const f = [0, Math.cos(p), -Math.sin(p)];
  const u = [0, Math.sin(p), Math.cos(p)];
  const k = (2 * Math.tan((c.fov_deg * Math.PI) / 360)) / height;
  const rot = (c.rotation_deg * Math.PI) / 180;
  const light = c.light_dir;
  const norm = Math.hypot(light[0], light[1], light[2]);
  out.set([0, 0, c.height], S.POS);
  out.set(f, S.F);
  out.set([1, 0, 0], S.R);
  out.set(u, S.U);
  out[S.K] = k;
  out[S.W] = width;
  out[S.H] = height;
  out[S.SCALE] = c.texture_scale;
  out[S.COS] = Math.cos(rot);
  out[S.SIN] = Math.sin(rot);
  out.set(c.offset, S.OFFSET);
  out.set([light[0] / norm, light[1] / norm, light[2] / norm], S.LIGHT);
  out[S.TIME] = c.time;
  out[S.HORIZON] = height / 2 + f[2] / (u[2] * k);
  out[S.DZDY] = -k * u[2];
  if (c.geometry !== "plane") quadric(c, f, k, width, height, out);
  return out;
}

// clbl.scene.camera.quadric: the sphere or hyperboloid filling the frame, into its slots
function quadric(c, f, k, width, height, out) {
  const reach = c.geometry === "sphere" ? Math.hypot(width / 2, height / 2) : height / 2;
  const alpha = Math.atan(k * reach);
  const ratio = Math.sin(alpha) / Math.sin((CLBL_VIEWER.grazing_deg * Math.PI) / 180);
  if (!(ratio < 1)) {
    report(`the field of view ${c.fov_deg}° is too wide for a ${c.geometry} to fill the frame`);
    return;
  }
  const r = (c.height * ratio) / (1 - ratio);
  const d = r + c.height;
  out[S.GEOMETRY] = CLBL_VIEWER.scene.geometries.indexOf(c.geometry);
  out[S.RADIUS] = r;
  out[S.C0] = c.height * (2 * r + c.height);
  out.set([d * f[0], d * f[1], c.height + d * f[2]], S.CENTRE);
}

const VERTEX = `#version 300 es
in vec2 in_pos;
void main() { gl_Position = vec4(in_pos, 0.0, 1.0); }
`;

function compile(gl, type, source, label) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    report(`${label}: ${gl.getShaderInfoLog(shader)}`);
    return null;
  }
  return shader;
}

function makeView(canvas, fragment, label) {
  const gl = canvas.getContext("webgl2", { antialias: false, preserveDrawingBuffer: true });
  if (!gl) {
    report(`${label}: no WebGL2 context`);
    return null;
  }
  const vs = compile(gl, gl.VERTEX_SHADER, VERTEX, `${label} vertex shader`);
  const fs = compile(gl, gl.FRAGMENT_SHADER, fragment, `${label} fragment shader`);
  if (!vs || !fs) return null;
  const program = gl.createProgram();
  gl.attachShader(program, vs);
  gl.attachShader(program, fs);
  gl.bindAttribLocation(program, 0, "in_pos");
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    report(`${label}: ${gl.getProgramInfoLog(program)}`);
    return null;
  }
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
  gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  status.compiled[label] = true;
  return {
    draw(camera) {
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.useProgram(program);
      const cam = gl.getUniformLocation(program, "clbl_cam");
      if (cam) gl.uniform1fv(cam, cameraParams(camera, canvas.width, canvas.height));
      const sigma = gl.getUniformLocation(program, "clbl_sigma_px");
      if (sigma) gl.uniform1f(sigma, CLBL_VIEWER.sigma_px);
      gl.clearColor(0, 0, 0, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    },
  };
}

// within the open interval clbl.scene.camera.CAMERA_LIMITS gives the setting (null: unbounded)
function inLimits(name, value) {
  const [low, high] = CLBL_VIEWER.limits[name] || [null, null];
  return (low === null || value > low) && (high === null || value < high);
}

// a view given in the address, e.g. viewer.html#height=1.5&pitch=30&rotation=20&offset=0.5,0.3
function fromHash(camera) {
  const keys = { height: "height", pitch: "pitch_deg", rotation: "rotation_deg", fov: "fov_deg",
                 scale: "texture_scale" };
  for (const part of window.location.hash.slice(1).split("&")) {
    const [key, value] = part.split("=");
    if (!value) continue;
    if (key === "geometry") {
      if (CLBL_VIEWER.geometries.includes(value)) camera.geometry = value;
      else report(`unknown geometry in the address: ${value}`);
    } else if (key === "offset") {
      const xy = value.split(",").map(Number);
      if (xy.length === 2 && xy.every(Number.isFinite)) camera.offset = xy;
      else report(`bad offset in the address: ${value}`);
    } else if (key in keys && Number.isFinite(Number(value)) &&
               inLimits(keys[key], Number(value))) {
      camera[keys[key]] = Number(value);
    } else {
      report(`unknown or bad view setting in the address: ${part}`);
    }
  }
  return camera;
}

function start() {
  const camera = fromHash(Object.assign({}, CLBL_VIEWER.camera));
  const views = CLBL_VIEWER.programs.map((p) =>
    makeView(document.getElementById(p.canvas), p.fragment, p.label));
  let pending = false;
  const describe = document.getElementById("camera");
  function draw() {
    pending = false;
    for (const v of views) if (v) v.draw(camera);
    if (describe) {
      describe.textContent = `${camera.geometry}, height ${camera.height.toFixed(2)}, pitch ${camera.pitch_deg.toFixed(1)}°, ` +
        `rotation ${camera.rotation_deg.toFixed(1)}°, offset (${camera.offset[0].toFixed(2)}, ` +
        `${camera.offset[1].toFixed(2)})`;
    }
  }
  function redraw() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  }
  // drag: turn (rotation about the plane normal) and tilt (pitch); scroll: move over the plane
  let last = null;
  for (const p of CLBL_VIEWER.programs) {
    const canvas = document.getElementById(p.canvas);
    canvas.addEventListener("pointerdown", (e) => {
      last = [e.clientX, e.clientY];
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!last) return;
      camera.rotation_deg += 0.3 * (e.clientX - last[0]);
      const low = camera.geometry === "plane" ? -camera.fov_deg / 2 + 1 : -89;
      camera.pitch_deg = Math.min(89, Math.max(low, camera.pitch_deg + 0.2 * (e.clientY - last[1])));
      last = [e.clientX, e.clientY];
      redraw();
    });
    canvas.addEventListener("pointerup", () => { last = null; });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const step = -0.002 * e.deltaY;
      if (e.shiftKey) {
        camera.height = Math.min(50, Math.max(0.05, camera.height * Math.exp(step)));
      } else {  // forward over the plane: the texture offset of a camera moved along +y
        const r = (camera.rotation_deg * Math.PI) / 180;
        const d = step * camera.height;
        camera.offset = [camera.offset[0] - camera.texture_scale * Math.sin(r) * d,
                         camera.offset[1] + camera.texture_scale * Math.cos(r) * d];
      }
      redraw();
    }, { passive: false });
  }
  const choice = document.getElementById("geometry");
  if (choice) {
    choice.value = camera.geometry;
    choice.addEventListener("change", () => { camera.geometry = choice.value; redraw(); });
  }
  draw();
  status.ready = status.errors.length === 0;
  const el = document.getElementById("status");
  if (el && status.ready) el.textContent = "ready";
  document.title = (status.ready ? "ready: " : "error: ") + document.title;
}

start();
