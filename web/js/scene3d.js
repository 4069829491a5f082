// The robot and the arm in 3D with three.js, from GET /api/scene and the `poses` of telemetry.
//
// /api/scene: {"v":1,"robot":"emu","geoms":[{name, group: "robot"|"arm", type, size[3], rgba[4]}],
//              "shoulder":[x,y,z], "robot_origin":[x,y,z]}
// telemetry:  "poses": [[px,py,pz,qw,qx,qy,qz], ...], one world pose per geom, in that order.
// Both are in MuJoCo's world frame (x forward, y left, z up, metres); a root group turns that
// frame into three.js's (y up), so the poses are applied as they come.
//
// three.js (about 1.5 MB of modules) is imported only once /api/scene has answered.
import { authHeaders } from "./connection.js";

let THREE = null;
let OrbitControls = null;

// One three.js geometry for a MuJoCo geom (sizes in MuJoCo's convention).
function geometryOf(type, size) {
  const [a, b, c] = size;
  let g;
  switch (type) {
    case "capsule": // radius a, half-length b along local z
      g = new THREE.CapsuleGeometry(a, 2 * b, 6, 16);
      g.rotateX(Math.PI / 2); // three.js builds it along y
      return g;
    case "cylinder":
      g = new THREE.CylinderGeometry(a, a, 2 * b, 20);
      g.rotateX(Math.PI / 2);
      return g;
    case "box": // half-extents
      return new THREE.BoxGeometry(2 * a, 2 * b, 2 * c);
    case "sphere":
      return new THREE.SphereGeometry(a, 20, 14);
    case "ellipsoid":
      g = new THREE.SphereGeometry(1, 20, 14);
      g.scale(a, b, c);
      return g;
    default:
      return null;
  }
}

function webglAvailable() {
  try {
    const c = document.createElement("canvas");
    return !!(c.getContext("webgl2") || c.getContext("webgl"));
  } catch {
    return false;
  }
}

export class SceneView {
  constructor(container, messageEl, legendEl) {
    this.container = container;
    this.messageEl = messageEl;
    this.legendEl = legendEl;
    this.meshes = []; // one per geom, in /api/scene order, or null for an unknown type
    this.ready = false;
    this.dirty = false;
    this.framed = false;
    this.sawFrame = false;
    this.posesSeen = false;
    this.state = "loading";
  }

  message(text) {
    this.messageEl.textContent = text;
    this.messageEl.hidden = !text;
  }

  // Loads the scene description; a 404 (a server without it) leaves a message in the panel.
  async load(token) {
    let r;
    try {
      r = await fetch("/api/scene", { headers: authHeaders(token), cache: "no-store" });
    } catch {
      this.fail("3D view unavailable: the server cannot be reached");
      return;
    }
    if (r.status === 404) {
      this.fail("3D view unavailable: this server does not offer /api/scene.");
      return;
    }
    if (!r.ok) {
      this.fail(`3D view unavailable: /api/scene answered ${r.status}`);
      return;
    }
    let scene;
    try {
      scene = await r.json();
    } catch {
      this.fail("3D view unavailable: /api/scene is not valid JSON");
      return;
    }
    if (!scene || scene.v !== 1 || !Array.isArray(scene.geoms)) {
      this.fail("3D view unavailable: /api/scene has an unknown format");
      return;
    }
    if (!webglAvailable()) {
      this.fail("3D view unavailable: this browser has no WebGL");
      return;
    }
    try {
      THREE = await import("three");
      ({ OrbitControls } = await import("three/addons/controls/OrbitControls.js"));
    } catch (e) {
      this.fail(`3D view unavailable: three.js did not load (${e.message})`);
      return;
    }
    this.build(scene);
  }

  fail(text) {
    this.state = "unavailable";
    this.message(text);
  }

  build(scene) {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setSize(w, h);
    this.renderer.domElement.className = "scene-canvas";
    this.container.prepend(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f6f8);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, 4, 3);
    this.scene.add(sun);

    // MuJoCo world (z up) -> three.js (y up): (x, y, z) -> (x, z, -y).
    this.world = new THREE.Group();
    this.world.rotation.x = -Math.PI / 2;
    this.scene.add(this.world);

    for (const geom of scene.geoms) {
      const g = geometryOf(geom.type, geom.size || [0.01, 0.01, 0.01]);
      if (!g) {
        this.meshes.push(null);
        continue;
      }
      const [r, gr, b, a] = geom.rgba || [0.6, 0.6, 0.6, 1];
      const material = new THREE.MeshStandardMaterial({
        color: new THREE.Color(r, gr, b),
        transparent: a < 1,
        opacity: a,
        roughness: 0.6,
        metalness: geom.group === "robot" ? 0.2 : 0.0,
      });
      const mesh = new THREE.Mesh(g, material);
      mesh.name = geom.name || "";
      mesh.visible = false; // until its first pose
      this.world.add(mesh);
      this.meshes.push(mesh);
    }

    // Markers: the shoulder (a yellow sphere) and the robot origin (a smaller black one, drawn over
    // it where they coincide, as on the ABLE, with axes x red, y green, z blue).
    if (Array.isArray(scene.shoulder)) {
      const m = new THREE.Mesh(
        new THREE.SphereGeometry(0.025, 16, 12),
        new THREE.MeshBasicMaterial({ color: 0xf2b705, depthTest: false }),
      );
      m.renderOrder = 10;
      m.position.fromArray(scene.shoulder);
      this.world.add(m);
    }
    if (Array.isArray(scene.robot_origin)) {
      const axes = new THREE.AxesHelper(0.15);
      axes.position.fromArray(scene.robot_origin);
      axes.material.depthTest = false;
      axes.renderOrder = 10;
      this.world.add(axes);
      const dot = new THREE.Mesh(
        new THREE.SphereGeometry(0.012, 12, 10),
        new THREE.MeshBasicMaterial({ color: 0x222222, depthTest: false }),
      );
      dot.renderOrder = 10;
      dot.position.fromArray(scene.robot_origin);
      this.world.add(dot);
    }
    this.anchor = new THREE.Vector3().fromArray(scene.shoulder || scene.robot_origin || [0, 0, 0]);

    this.camera = new THREE.PerspectiveCamera(40, w / h, 0.02, 50);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.addEventListener("change", () => (this.dirty = true));
    new ResizeObserver(() => this.resize()).observe(this.container);

    this.ready = true;
    this.state = "waiting";
    this.legendEl.hidden = false;
    this.message("waiting for poses in the telemetry…");
    this.frameCamera();
  }

  // Points the camera at the scene's bounding box, seen from the front-right and above.
  frameCamera() {
    this.world.updateMatrixWorld(true);
    const box = new THREE.Box3();
    for (const m of this.meshes) if (m && m.visible) box.expandByObject(m);
    const anchor = this.anchor.clone().applyMatrix4(this.world.matrixWorld);
    box.expandByPoint(anchor);
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(0.4, box.getSize(new THREE.Vector3()).length() / 2);
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    // In three.js axes: MuJoCo forward x stays x, MuJoCo left y is -z, up is y.
    const from = new THREE.Vector3(1.0, 0.7, 0.9).normalize().multiplyScalar(distance * 0.9);
    this.camera.position.copy(centre).add(from);
    this.controls.target.copy(centre);
    this.controls.update();
    this.dirty = true;
  }

  // A telemetry frame: its poses, if it has them.
  update(frame) {
    if (!this.ready) return;
    this.sawFrame = true;
    const poses = frame.poses;
    if (!Array.isArray(poses)) {
      if (!this.posesSeen) this.message("no poses in the telemetry: the 3D view cannot move");
      return;
    }
    const n = Math.min(poses.length, this.meshes.length);
    for (let i = 0; i < n; i++) {
      const m = this.meshes[i];
      const p = poses[i];
      if (!m || !Array.isArray(p) || p.length < 7 || p.some((x) => x == null)) continue;
      m.position.set(p[0], p[1], p[2]);
      m.quaternion.set(p[4], p[5], p[6], p[3]); // MuJoCo (w, x, y, z) -> three.js (x, y, z, w)
      m.visible = true;
    }
    if (!this.posesSeen) {
      this.posesSeen = true;
      this.state = "live";
      this.message("");
      this.frameCamera();
    }
    this.dirty = true;
  }

  resize() {
    if (!this.ready) return;
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  // Called once per animation frame.
  draw() {
    if (!this.ready || !this.dirty) return;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
  }
}
