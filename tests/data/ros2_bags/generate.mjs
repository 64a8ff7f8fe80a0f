// Writes the ROS 2 test recordings of tests/data/ros2_bags/ with the
// official writers, not the project's code: the MCAP file by @mcap/core's
// McapWriter (LZ4 chunks, lz4js), the messages CDR-encoded by
// @foxglove/rosmsg2-serialization from the ROS 2 message definitions below
// (parsed by @foxglove/rosmsg); the images rendered here, in this script
// (a chessboard seen through a pinhole camera, 3 x 3 supersampled) and
// PNG-encoded by pngjs. make_db3.py then stores the same CDR bytes in a
// rosbag2 SQLite (.db3) bag.
//
// The recording: a camera on the hand of a robot whose base is fixed,
// looking at a 6 x 9 inner-corner chessboard (20 mm squares); the hand
// stops for 0.8 s at each of 8 postures and moves 0.6 s between them
// (smooth start and stop); /tf base_link -> tool0 at 100 Hz, /tf_static
// world -> base_link, /joint_states at 100 Hz (the joints of
// cartesian.urdf: x, y, z, then yaw, pitch, roll, R = Rz Ry Rx, reaching
// each posture's base_from_hand, moving linearly between them); the camera
// at 5 Hz (sensor_msgs/msg/CompressedImage,
// PNG; every frame rendered at the hand's pose at its exposure) with
// sensor_msgs/msg/CameraInfo. Beside the bags: views/view_NN.png (each
// posture's still image, the same bytes as the bag's still frames) and
// poses.txt (each posture's base_from_hand, matrix4x4 row by row, m) and
// joints.txt (each posture's joint angles) for the folder imports they are
// compared with, and truth.yaml.
//
//   cd tests/data/ros2_bags && npm ci && node generate.mjs && python3 make_db3.py
//
// `node generate.mjs --small` writes the bag reader fuzzer's seeds instead
// (small/: 2 postures, 32 x 24 images, /tf at 20 Hz; then
// `python3 make_db3.py small`, and small/recording.mcap and
// small/recording_db3/recording_db3_0.db3 go to tests/fuzz/corpus/bag_reader/).
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import lz4 from "lz4js";
import { PNG } from "pngjs";
import fs from "node:fs";

// --- ROS 2 message definitions (as `ros2 interface show` prints them).
const HEADER = `
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec`;
const DEFINITIONS = {
  "sensor_msgs/msg/CompressedImage": `std_msgs/Header header
string format
uint8[] data` + HEADER,
  "sensor_msgs/msg/CameraInfo": `std_msgs/Header header
uint32 height
uint32 width
string distortion_model
float64[] d
float64[9] k
float64[9] r
float64[12] p
uint32 binning_x
uint32 binning_y
sensor_msgs/RegionOfInterest roi
================================================================================
MSG: sensor_msgs/RegionOfInterest
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify` + HEADER,
  "sensor_msgs/msg/JointState": `std_msgs/Header header
string[] name
float64[] position
float64[] velocity
float64[] effort` + HEADER,
  "tf2_msgs/msg/TFMessage": `geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
geometry_msgs/Transform transform
================================================================================
MSG: geometry_msgs/Transform
geometry_msgs/Vector3 translation
geometry_msgs/Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1` + HEADER,
};
const writers = {};
for (const [type, text] of Object.entries(DEFINITIONS)) writers[type] = new MessageWriter(parse(text, { ros2: true }));

// --- Small rigid-motion helpers: rotations as 3 x 3 row-major arrays.
const matmul = (a, b) => {
  const c = new Array(9).fill(0);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
};
const matvec = (a, v) => [0, 1, 2].map((i) => a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2]);
const transpose = (a) => [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]];
const axisAngle = (axis, angle) => {
  const n = Math.hypot(...axis);
  const [x, y, z] = axis.map((v) => v / n);
  const c = Math.cos(angle), s = Math.sin(angle), t = 1 - c;
  return [t * x * x + c, t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c, t * y * z - s * x,
          t * x * z - s * y, t * y * z + s * x, t * z * z + c];
};
const compose = (a, b) => ({ R: matmul(a.R, b.R), t: matvec(a.R, b.t).map((v, i) => v + a.t[i]) });
const inverse = (a) => {
  const Rt = transpose(a.R);
  return { R: Rt, t: matvec(Rt, a.t).map((v) => -v) };
};
const quatOf = (R) => {  // [x, y, z, w], w >= 0
  const tr = R[0] + R[4] + R[8];
  let q;
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    q = [(R[7] - R[5]) / s, (R[2] - R[6]) / s, (R[3] - R[1]) / s, s / 4];
  } else if (R[0] > R[4] && R[0] > R[8]) {
    const s = Math.sqrt(1 + R[0] - R[4] - R[8]) * 2;
    q = [s / 4, (R[1] + R[3]) / s, (R[2] + R[6]) / s, (R[7] - R[5]) / s];
  } else if (R[4] > R[8]) {
    const s = Math.sqrt(1 + R[4] - R[0] - R[8]) * 2;
    q = [(R[1] + R[3]) / s, s / 4, (R[5] + R[7]) / s, (R[2] - R[6]) / s];
  } else {
    const s = Math.sqrt(1 + R[8] - R[0] - R[4]) * 2;
    q = [(R[2] + R[6]) / s, (R[5] + R[7]) / s, s / 4, (R[3] - R[1]) / s];
  }
  const n = Math.hypot(...q) * (q[3] < 0 ? -1 : 1);
  return q.map((v) => v / n);
};
const matOf = ([x, y, z, w]) => [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                                 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                                 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)];
const slerp = (a, b, w) => {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const bb = d < 0 ? b.map((v) => -v) : b;
  d = Math.abs(d);
  if (d > 0.9999995) return a.map((v, i) => v + w * (bb[i] - v));
  const th = Math.acos(d), s = Math.sin(th);
  return a.map((v, i) => (Math.sin((1 - w) * th) * v + Math.sin(w * th) * bb[i]) / s);
};

// --- The scene.
const SMALL = process.argv[2] === "--small";
const OUT = SMALL ? "small/" : "";
if (SMALL) fs.mkdirSync("small", { recursive: true });
const WIDTH = SMALL ? 32 : 320, HEIGHT = SMALL ? 24 : 240, F = SMALL ? 33 : 330;
const CX = (WIDTH - 1) / 2, CY = (HEIGHT - 1) / 2;
const ROWS = 6, COLS = 9, SQUARE = 0.02;  // inner corners, m
const board_from_base = { R: axisAngle([0, 0, 1], 0.3), t: [0.5, -0.2, -0.6] };
const hand_from_camera = { R: matmul(axisAngle([0, 0, 1], Math.PI / 2), axisAngle([1, 0, 0], 0.1)), t: [0.03, -0.05, 0.08] };
const centre = [(COLS - 1) * SQUARE / 2, (ROWS - 1) * SQUARE / 2, 0];
const all_postures = [  // tilt about x, tilt about y, roll, distance (m)
  [0.00, 0.35, 0.10, 0.36], [0.30, -0.20, -0.25, 0.40], [-0.35, 0.10, 0.30, 0.38], [0.20, 0.30, -0.15, 0.34],
  [-0.25, -0.35, 0.20, 0.42], [0.40, 0.05, 0.45, 0.37], [-0.10, -0.40, -0.40, 0.35], [0.15, 0.25, 0.60, 0.41],
];
const postures = SMALL ? all_postures.slice(0, 2) : all_postures;
const board_from_camera = postures.map(([ax, ay, roll, d]) => {
  const R = matmul(matmul(axisAngle([1, 0, 0], ax), axisAngle([0, 1, 0], ay)), axisAngle([0, 0, 1], roll));
  const z = [R[2], R[5], R[8]];  // the optical axis, towards the board (+z of the board frame)
  return { R, t: centre.map((c, i) => c - d * z[i]) };
});
const base_from_hand = board_from_camera.map((bc) => compose(compose(inverse(board_from_base), bc), inverse(hand_from_camera)));

function render(bc) {
  const img = new Uint8Array(WIDTH * HEIGHT);
  const n = 3;
  for (let v = 0; v < HEIGHT; v++) {
    for (let u = 0; u < WIDTH; u++) {
      let sum = 0;
      for (let a = 0; a < n; a++) {
        for (let b = 0; b < n; b++) {
          const ray = matvec(bc.R, [(u - 0.5 + (a + 0.5) / n - CX) / F, (v - 0.5 + (b + 0.5) / n - CY) / F, 1]);
          const s = -bc.t[2] / ray[2];
          let level = 128;
          if (s > 0) {
            const x = bc.t[0] + s * ray[0], y = bc.t[1] + s * ray[1];
            const i = Math.floor(x / SQUARE) + 1, j = Math.floor(y / SQUARE) + 1;  // squares -1 .. COLS, ROWS
            if (x >= -2 * SQUARE && x <= (COLS + 1) * SQUARE && y >= -2 * SQUARE && y <= (ROWS + 1) * SQUARE) {
              level = i >= 0 && i <= COLS && j >= 0 && j <= ROWS && (i + j) % 2 === 0 ? 35 : 220;
            }
          }
          sum += level;
        }
      }
      img[v * WIDTH + u] = Math.round(sum / (n * n));
    }
  }
  return img;
}
function png(pixels) {
  const p = new PNG({ width: WIDTH, height: HEIGHT, colorType: 0, inputColorType: 0, bitDepth: 8 });
  p.data = Buffer.from(pixels);
  return PNG.sync.write(p, { colorType: 0, inputColorType: 0 });
}

// --- The timeline.
const START = 100, STILL = 0.8, MOVE = 0.6, TF_HZ = SMALL ? 20 : 100, CAMERA_HZ = 5, PHASE = 0.033;
const END = START + (STILL + MOVE) * (postures.length - 1) + STILL;
function handAt(t) {
  const period = STILL + MOVE;
  let k = Math.max(0, Math.floor((t - START) / period));
  if (k >= postures.length - 1) return base_from_hand[postures.length - 1];
  const inside = t - START - k * period;
  if (inside <= STILL) return base_from_hand[k];
  const s = (inside - STILL) / MOVE, w = s * s * (3 - 2 * s);
  const a = base_from_hand[k], b = base_from_hand[k + 1];
  return { R: matOf(slerp(quatOf(a.R), quatOf(b.R), w)), t: a.t.map((v, i) => (1 - w) * v + w * b.t[i]) };
}
// cartesian.urdf's joints at a pose: x, y, z, yaw, pitch, roll.
const jointsOf = (p) => [p.t[0], p.t[1], p.t[2], Math.atan2(p.R[3], p.R[0]), Math.asin(-p.R[6]), Math.atan2(p.R[7], p.R[8])];
const posture_joints = base_from_hand.map(jointsOf);
function jointsAt(t) {
  const period = STILL + MOVE;
  const k = Math.max(0, Math.floor((t - START) / period));
  if (k >= postures.length - 1) return posture_joints[postures.length - 1];
  const inside = t - START - k * period;
  if (inside <= STILL) return posture_joints[k];
  const w = (inside - STILL) / MOVE;
  return posture_joints[k].map((v, i) => (1 - w) * v + w * posture_joints[k + 1][i]);
}
const stampOf = (t) => {
  const ns = BigInt(Math.round(t * 1e9));
  return { sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n), ns };
};
const transformMsg = (parent, child, t, pose) => {
  const q = quatOf(pose.R), { sec, nanosec } = stampOf(t);
  return { header: { stamp: { sec, nanosec }, frame_id: parent }, child_frame_id: child,
           transform: { translation: { x: pose.t[0], y: pose.t[1], z: pose.t[2] }, rotation: { x: q[0], y: q[1], z: q[2], w: q[3] } } };
};

const messages = [];  // { topic, type, ns, bytes }
const add = (topic, type, t, msg) => messages.push({ topic, type, ns: stampOf(t).ns, bytes: writers[type].writeMessage(msg) });
add("/tf_static", "tf2_msgs/msg/TFMessage", START, { transforms: [transformMsg("world", "base_link", START, { R: [1, 0, 0, 0, 1, 0, 0, 0, 1], t: [0, 0, 0] })] });
for (let i = 0; START + i / TF_HZ <= END + 1e-9; i++) {
  const t = START + i / TF_HZ;
  add("/tf", "tf2_msgs/msg/TFMessage", t, { transforms: [transformMsg("base_link", "tool0", t, handAt(t))] });
  const { sec, nanosec } = stampOf(t);
  add("/joint_states", "sensor_msgs/msg/JointState", t, {
    header: { stamp: { sec, nanosec }, frame_id: "" }, name: ["x", "y", "z", "yaw", "pitch", "roll"],
    position: jointsAt(t), velocity: [], effort: [] });
}
const views = [];
for (let j = 0; START + PHASE + j / CAMERA_HZ <= END; j++) {
  const t = START + PHASE + j / CAMERA_HZ;
  const bh = handAt(t);
  const bytes = png(render(compose(compose(board_from_base, bh), hand_from_camera)));
  const { sec, nanosec } = stampOf(t);
  const header = { stamp: { sec, nanosec }, frame_id: "camera_optical_frame" };
  add("/camera/image_raw/compressed", "sensor_msgs/msg/CompressedImage", t, { header, format: "png", data: bytes });
  add("/camera/camera_info", "sensor_msgs/msg/CameraInfo", t, {
    header, height: HEIGHT, width: WIDTH, distortion_model: "plumb_bob", d: [0, 0, 0, 0, 0],
    k: [F, 0, CX, 0, F, CY, 0, 0, 1], r: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [F, 0, CX, 0, 0, F, CY, 0, 0, 0, 1, 0],
    binning_x: 0, binning_y: 0, roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false } });
  // The still image of each posture (its first frame at rest).
  const k = Math.floor((t - START) / (STILL + MOVE));
  if (k < postures.length && t - START - k * (STILL + MOVE) <= STILL && views[k] === undefined) views[k] = bytes;
}
messages.sort((a, b) => (a.ns < b.ns ? -1 : a.ns > b.ns ? 1 : 0));

// --- The MCAP file.
class FileWritable {
  constructor(path) { this.fd = fs.openSync(path, "w"); this.pos = 0n; }
  async write(buffer) { fs.writeSync(this.fd, buffer); this.pos += BigInt(buffer.byteLength); }
  position() { return this.pos; }
  close() { fs.closeSync(this.fd); }
}
const file = new FileWritable(OUT + "recording.mcap");
const writer = new McapWriter({
  writable: file, chunkSize: 256 * 1024,
  compressChunk: (data) => ({ compression: "lz4", compressedData: lz4.compress(data) }),
});
await writer.start({ profile: "ros2", library: "activecal tests/data/ros2_bags/generate.mjs (@mcap/core)" });
const channels = {};
for (const m of messages) {
  if (channels[m.topic] === undefined) {
    const schemaId = await writer.registerSchema({ name: m.type, encoding: "ros2msg", data: new TextEncoder().encode(DEFINITIONS[m.type]) });
    channels[m.topic] = await writer.registerChannel({ topic: m.topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
  }
  await writer.addMessage({ channelId: channels[m.topic], sequence: 0, logTime: m.ns, publishTime: m.ns, data: m.bytes });
}
await writer.end();
file.close();

// --- What make_db3.py stores, and the folder import's files.
fs.writeFileSync(OUT + "messages.json", JSON.stringify(messages.map((m) => ({ topic: m.topic, type: m.type, ns: m.ns.toString(), data: Buffer.from(m.bytes).toString("base64") }))));
if (SMALL) process.exit(0);
fs.mkdirSync("views", { recursive: true });
views.forEach((bytes, k) => fs.writeFileSync(`views/view_${String(k).padStart(2, "0")}.png`, bytes));
const row = (p) => [0, 1, 2].map((i) => [p.R[3 * i], p.R[3 * i + 1], p.R[3 * i + 2], p.t[i]].map((v) => v.toPrecision(17)).join(" ")).join(" ") + " 0 0 0 1";
fs.writeFileSync("poses.txt", base_from_hand.map(row).join("\n") + "\n");
fs.writeFileSync("joints.txt", posture_joints.map((q) => q.map((v) => v.toPrecision(17)).join(" ")).join("\n") + "\n");
const he = quatOf(hand_from_camera.R);
fs.writeFileSync("truth.yaml", `# generate.mjs's scene
hand_from_camera: {translation: [${hand_from_camera.t.join(", ")}], quaternion_xyzw: [${he.join(", ")}]}
camera: {width: ${WIDTH}, height: ${HEIGHT}, f: ${F}, cx: ${CX}, cy: ${CY}}
target: {type: chessboard, rows: ${ROWS}, cols: ${COLS}, square: ${SQUARE}}
frames: ${views.length} postures, ${messages.filter((m) => m.topic.startsWith("/camera/image")).length} images
`);
console.log(`recording.mcap: ${messages.length} messages, ${views.length} postures`);
