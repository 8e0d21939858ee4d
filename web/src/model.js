// model.js: the runner model as the front end needs it (shared spec model.md):
// the 13 point and 12 segment names, Table 4, the default sole, strike-index
// patterns, poses built from segment angles (the reference posture and the
// built-in RFS / FFS example states), and joint rotations for the what-if
// page. Pure functions, no DOM, no network. Units: m, kg, s, rad (degrees
// only where a name says _deg).

export const POINTS = ['hip', 'shoulder', 'head', 'elbow_r', 'hand_r', 'elbow_l', 'hand_l',
  'knee_r', 'ankle_r', 'foot_r', 'knee_l', 'ankle_l', 'foot_l'];

// segment: [proximal, distal]
export const SEGMENTS = {
  trunk: ['hip', 'shoulder'], head: ['shoulder', 'head'],
  arm_r: ['shoulder', 'elbow_r'], forearm_r: ['elbow_r', 'hand_r'],
  arm_l: ['shoulder', 'elbow_l'], forearm_l: ['elbow_l', 'hand_l'],
  thigh_r: ['hip', 'knee_r'], shank_r: ['knee_r', 'ankle_r'], hindfoot_r: ['ankle_r', 'foot_r'],
  thigh_l: ['hip', 'knee_l'], shank_l: ['knee_l', 'ankle_l'], hindfoot_l: ['ankle_l', 'foot_l'],
};
export const SEGMENT_NAMES = Object.keys(SEGMENTS);

export const VARIANTS = ['full', 'hat', '4seg', '3seg', '2seg'];
export const VARIANT_LABEL = {
  full: 'full (12 seg, 14 DOF)', hat: 'HAT (9 DOF)', '4seg': '4 segments', '3seg': '3 segments', '2seg': '2 segments',
};

// Table 4 of the paper (subject 72 kg, 1.75 m); inertia read as kg m^2 (model.md)
export const TABLE4 = {
  trunk: [0.487, 0.264, 0.0, 34.279, 0.364], head: [0.237, 0.213, 0.038, 4.642, 0.018],
  arm_r: [0.226, 0.158, 0.0, 1.996, 0.011], forearm_r: [0.227, 0.105, 0.0, 1.407, 0.005],
  arm_l: [0.198, 0.138, 0.0, 1.743, 0.010], forearm_l: [0.336, 0.156, 0.0, 2.085, 0.008],
  thigh_r: [0.397, 0.138, 0.0, 7.864, 0.082], shank_r: [0.438, 0.163, 0.0, 3.588, 0.038],
  hindfoot_r: [0.137, 0.03, -0.006, 1.124, 0.004], thigh_l: [0.400, 0.139, 0.0, 7.933, 0.083],
  shank_l: [0.450, 0.167, 0.0, 3.692, 0.039], hindfoot_l: [0.132, 0.029, -0.006, 1.086, 0.004],
};
export const TABLE4_MASS = 72;
export const TABLE4_HEIGHT = 1.75;

/** The default table as {segment: {length, com: [x, y], mass, inertia}}. */
export function defaultAnthropometrics() {
  const out = {};
  for (const [s, [L, cx, cy, m, I]] of Object.entries(TABLE4)) out[s] = { length: L, com: [cx, cy], mass: m, inertia: I };
  return out;
}

/** Table 4 scaled to a subject (model.md): masses by mass, lengths and COM
 *  by height, inertias by (mass ratio)(length ratio)^2. */
export function scaledAnthropometrics(mass, height) {
  const km = mass / TABLE4_MASS, kl = height / TABLE4_HEIGHT;
  const out = {};
  for (const [s, [L, cx, cy, m, I]] of Object.entries(TABLE4)) {
    out[s] = { length: L * kl, com: [cx * kl, cy * kl], mass: m * km, inertia: I * km * kl * kl };
  }
  return out;
}

export const sumMass = (anthro) => Object.values(anthro).reduce((a, s) => a + s.mass, 0);

/** The default sole (model.md) of a hindfoot of length L, in the hindfoot
 *  frame: the line through (SI 0.15: l1 = 0.096 L/0.132, beta 78 deg) and
 *  (SI 0.73: P1), SI linear along it. Returns {heel, toe} (m). */
export function defaultSole(L) {
  const k = L / 0.132, b = 78 * Math.PI / 180;
  const a = [0.096 * k * Math.cos(-b), 0.096 * k * Math.sin(-b)];
  const p = [L, 0];
  const d = [(p[0] - a[0]) / 0.58, (p[1] - a[1]) / 0.58]; // per unit SI
  return { heel: [a[0] - 0.15 * d[0], a[1] - 0.15 * d[1]], toe: [p[0] + 0.27 * d[0], p[1] + 0.27 * d[1]] };
}

/** Contact point of a given SI in the hindfoot frame, and its (l1, beta_deg). */
export function contactFromSI(sole, si) {
  const q = [sole.heel[0] + si * (sole.toe[0] - sole.heel[0]), sole.heel[1] + si * (sole.toe[1] - sole.heel[1])];
  return { q, l1: Math.hypot(q[0], q[1]), beta_deg: -Math.atan2(q[1], q[0]) * 180 / Math.PI };
}

export function patternOfSI(si) {
  if (si == null || !Number.isFinite(si)) return null;
  if (si <= 0.335) return 'RFS';
  if (si < 0.675) return 'MFS';
  return 'FFS';
}
// valid SI ranges of the patterns (model.md) for shading the SI plots
export const PATTERN_RANGES = { RFS: [0, 0.33], MFS: [0.34, 0.67], FFS: [0.68, 1] };

/** World position of the contact point Q: P2 + l1 (cos(th - beta), sin(th - beta)). */
export function contactPoint(points, foot, l1, beta_deg) {
  const s = foot === 'right' ? '_r' : '_l';
  const p2 = points['ankle' + s], p1 = points['foot' + s];
  const th = Math.atan2(p1[1] - p2[1], p1[0] - p2[0]);
  const a = th - beta_deg * Math.PI / 180;
  return [p2[0] + l1 * Math.cos(a), p2[1] + l1 * Math.sin(a)];
}

/* ---- poses from angles ---------------------------------------------------- */

// the tree of segments rooted at the hip, parents first
const ORDER = ['trunk', 'head', 'arm_r', 'forearm_r', 'arm_l', 'forearm_l',
  'thigh_r', 'shank_r', 'hindfoot_r', 'thigh_l', 'shank_l', 'hindfoot_l'];

const rad = (d) => d * Math.PI / 180;
const deg = (r) => r * 180 / Math.PI;

/** Points and velocities from the hip's position and velocity, each
 *  segment's absolute angle (deg) and angular rate (rad/s), and the
 *  segment lengths. Velocities by rigid-body kinematics, so the state is
 *  consistent: v_distal = v_proximal + omega x r. */
export function poseFromAngles(anthro, hip, vhip, angles_deg, omegas = {}) {
  const points = { hip: [...hip] }, velocities = { hip: [...vhip] };
  for (const s of ORDER) {
    const [p, d] = SEGMENTS[s];
    const L = anthro[s].length, a = rad(angles_deg[s]), w = omegas[s] || 0;
    const r = [L * Math.cos(a), L * Math.sin(a)];
    points[d] = [points[p][0] + r[0], points[p][1] + r[1]];
    velocities[d] = [velocities[p][0] - w * r[1], velocities[p][1] + w * r[0]];
  }
  return { points, velocities };
}

/** Segment absolute angles (deg) and rates (rad/s) from points and
 *  velocities: atan2(distal - proximal), (r x v_rel)/|r|^2 (model.md). */
export function anglesOf(points, velocities) {
  const angles = {}, omegas = {};
  for (const s of ORDER) {
    const [p, d] = SEGMENTS[s];
    if (!points[p] || !points[d]) continue; // a point the recording lacks
    const r = [points[d][0] - points[p][0], points[d][1] - points[p][1]];
    angles[s] = deg(Math.atan2(r[1], r[0]));
    if (velocities) {
      const v = [velocities[d][0] - velocities[p][0], velocities[d][1] - velocities[p][1]];
      omegas[s] = (r[0] * v[1] - r[1] * v[0]) / (r[0] * r[0] + r[1] * r[1]);
    }
  }
  return { angles, omegas };
}

/** Lengths measured from the points (for drawing measured states). */
export function lengthsOf(points) {
  const a = {};
  for (const s of ORDER) {
    const [p, d] = SEGMENTS[s];
    if (!points[p] || !points[d]) continue;
    a[s] = { length: Math.hypot(points[d][0] - points[p][0], points[d][1] - points[p][1]) };
  }
  return a;
}

/** Reference posture: upright trunk and head, arms a little apart with the
 *  elbows bent, the legs a short stride apart (so both show in the side
 *  view), soles flat, the lower heel on Y = 0. */
export function referencePosture(anthro) {
  const sole = defaultSole(anthro.hindfoot_l.length);
  const soleAngle = deg(Math.atan2(sole.toe[1] - sole.heel[1], sole.toe[0] - sole.heel[0]));
  const hf = -soleAngle; // hindfoot angle that puts the sole flat
  const angles = {
    trunk: 90, head: 90, arm_r: -78, forearm_r: -55, arm_l: -102, forearm_l: -80,
    thigh_r: -80, shank_r: -90, hindfoot_r: hf, thigh_l: -100, shank_l: -96, hindfoot_l: hf,
  };
  const zero = { points: null };
  zero.points = poseFromAngles(anthro, [0, 0], [0, 0], angles).points;
  // lift so the lower heel touches Y = 0
  let minY = Infinity;
  for (const f of ['l', 'r']) {
    const s = defaultSole(anthro['hindfoot_' + f].length);
    const p2 = zero.points['ankle_' + f], th = rad(angles['hindfoot_' + f]);
    for (const c of [s.heel, s.toe]) minY = Math.min(minY, p2[1] + c[0] * Math.sin(th) + c[1] * Math.cos(th));
  }
  return poseFromAngles(anthro, [0, -minY], [0, 0], angles);
}

/* ---- built-in example states (pre-impact, belt frame) --------------------- */

// The core's touchdown examples (core/src/posture.c, docs/postures.md): a
// runner at 8 km/h in the belt frame, left foot in contact. Absolute
// angles (deg), rates (rad/s), the contact ankle's position and velocity.
const SEG_ORDER = ['trunk', 'head', 'arm_r', 'forearm_r', 'arm_l', 'forearm_l',
  'thigh_r', 'shank_r', 'hindfoot_r', 'thigh_l', 'shank_l', 'hindfoot_l'];
const EXAMPLES = {
  RFS: {
    strike_index: 0.15, ankle: [0.0, 0.0955], ankle_vel: [0.865, -0.590],
    angle: [84, 88, -75, 10, -110, -60, -110, -165, -110, -64, -84, -18],
    rate: [-0.3, -0.3, 2.0, 1.0, -2.0, -1.0, 5.0, 3.0, 2.0, -0.725, -2.401, -1.0],
  },
  FFS: {
    strike_index: 0.73, ankle: [0.0, 0.0965], ankle_vel: [0.228, -0.675],
    angle: [82, 86, -75, 10, -110, -60, -110, -160, -105, -70, -88, -47],
    rate: [-0.3, -0.3, 2.0, 1.0, -2.0, -1.0, 5.0, 3.0, 2.0, -2.071, -2.654, -0.5],
  },
};
export const EXAMPLE_NAMES = Object.keys(EXAMPLES);

/** A built-in example: {points, velocities, contact_foot, strike_index}
 *  with the left foot in contact, rigid-body consistent. */
export function exampleState(name, anthro = defaultAnthropometrics()) {
  const e = EXAMPLES[name];
  const angles = {}, omegas = {};
  SEG_ORDER.forEach((sg, i) => { angles[sg] = e.angle[i]; omegas[sg] = e.rate[i]; });
  // walk from the contact ankle up to the hip: r = distal - proximal
  let hip = [...e.ankle], vhip = [...e.ankle_vel];
  for (const sg of ['shank_l', 'thigh_l']) {
    const L = anthro[sg].length, a = rad(angles[sg]), w = omegas[sg];
    const r = [L * Math.cos(a), L * Math.sin(a)];
    hip = [hip[0] - r[0], hip[1] - r[1]];
    vhip = [vhip[0] + w * r[1], vhip[1] - w * r[0]];
  }
  const pose = poseFromAngles(anthro, hip, vhip, angles, omegas);
  return { ...pose, contact_foot: 'left', strike_index: e.strike_index, label: name };
}

/* ---- joints for the what-if sliders ------------------------------------- */

// The what-if joints. A slider moves the distal segment (and everything
// beyond it) about the joint; sign +1 when a counter-clockwise turn of the
// distal segment is the positive anatomical direction (the runner faces +X):
// hip flexion, knee flexion, ankle dorsiflexion, forward trunk lean,
// shoulder flexion, elbow flexion.
export const JOINTS = [
  { id: 'hip_c', label: 'hip flexion (contact)', seg: 'thigh', rel: 'trunk', side: 'c', sign: 1 },
  { id: 'knee_c', label: 'knee flexion (contact)', seg: 'shank', rel: 'thigh', side: 'c', sign: -1 },
  { id: 'ankle_c', label: 'ankle dorsiflexion (contact)', seg: 'hindfoot', rel: 'shank', side: 'c', sign: 1 },
  { id: 'hip_s', label: 'hip flexion (swing)', seg: 'thigh', rel: 'trunk', side: 's', sign: 1 },
  { id: 'knee_s', label: 'knee flexion (swing)', seg: 'shank', rel: 'thigh', side: 's', sign: -1 },
  { id: 'trunk', label: 'trunk forward lean', seg: 'trunk', rel: null, side: null, sign: -1 },
  { id: 'shoulder', label: 'shoulder flexion (both)', seg: 'arm', rel: 'trunk', side: 'both', sign: 1 },
  { id: 'elbow', label: 'elbow flexion (both)', seg: 'forearm', rel: 'arm', side: 'both', sign: 1 },
];

const CHILDREN = {
  trunk: ['head', 'arm_r', 'arm_l'], head: [], arm_r: ['forearm_r'], forearm_r: [], arm_l: ['forearm_l'], forearm_l: [],
  thigh_r: ['shank_r'], shank_r: ['hindfoot_r'], hindfoot_r: [], thigh_l: ['shank_l'], shank_l: ['hindfoot_l'], hindfoot_l: [],
};
function subtree(seg) {
  const out = [seg];
  for (const c of CHILDREN[seg]) out.push(...subtree(c));
  return out;
}

/** Points and velocities by rigid-body kinematics from the contact ankle:
 *  its position and velocity, every segment's absolute angle (deg) and
 *  rate (rad/s), the segment lengths. The tree is walked from the contact
 *  ankle (hindfoot and shank of the contact leg, its thigh, then the rest
 *  from the hip), the base the core uses too (model.md). */
export function poseFromAnkle(lengths, foot, ankle, vankle, angles_deg, omegas) {
  const c = foot === 'right' ? 'r' : 'l';
  const points = { ['ankle_' + c]: [...ankle] }, velocities = { ['ankle_' + c]: [...vankle] };
  const put = (from, to, seg, sign) => { // sign +1: from is proximal; -1: from is distal
    if (angles_deg[seg] === undefined || !lengths[seg] || !points[from]) return; // segment not in the recording
    const L = lengths[seg].length, a = rad(angles_deg[seg]), w = omegas[seg] || 0;
    const r = [sign * L * Math.cos(a), sign * L * Math.sin(a)];
    points[to] = [points[from][0] + r[0], points[from][1] + r[1]];
    velocities[to] = [velocities[from][0] - w * r[1], velocities[from][1] + w * r[0]];
  };
  put('ankle_' + c, 'foot_' + c, 'hindfoot_' + c, 1);
  put('ankle_' + c, 'knee_' + c, 'shank_' + c, -1);
  put('knee_' + c, 'hip', 'thigh_' + c, -1);
  for (const s of ORDER) {
    const [p, d] = SEGMENTS[s];
    if (s.endsWith('_' + c) && /^(thigh|shank|hindfoot)/.test(s)) continue;
    put(p, d, s, 1);
  }
  return { points, velocities };
}

/** Rotate joints of a state by the given deltas (deg, positive = the
 *  joint's anatomical direction, JOINTS[].sign): the distal segment and
 *  everything beyond it (as seen from the hip) turn. Every segment keeps its
 *  angular rate and the contact ankle its velocity, so with no change the
 *  state is exactly the measured one (as the core reads it). Then the figure
 *  is translated so the contact point stays where it was (on the ground).
 *  Returns {points, velocities}. */
export function applyJointDeltas(state, deltas, contact) {
  const foot = state.contact_foot === 'right' ? 'r' : 'l';
  const swing = foot === 'r' ? 'l' : 'r';
  if (JOINTS.every((j) => !(deltas[j.id] || 0))) return { points: state.points, velocities: state.velocities };
  const { angles, omegas } = anglesOf(state.points, state.velocities);
  const lengths = lengthsOf(state.points);
  const a = { ...angles };
  for (const j of JOINTS) {
    const d = (deltas[j.id] || 0) * j.sign;
    if (!d) continue;
    const segs = j.side === 'c' ? [j.seg + '_' + foot] : j.side === 's' ? [j.seg + '_' + swing]
      : j.side === 'both' ? [j.seg + '_r', j.seg + '_l'] : [j.seg];
    for (const s of segs) for (const t of subtree(s)) if (t in a) a[t] += d;
  }
  const ank = state.points['ankle_' + foot], vank = state.velocities['ankle_' + foot];
  let pose = poseFromAnkle(lengths, state.contact_foot, ank, vank, a, omegas);
  if (contact) {
    const q = contactPoint(pose.points, state.contact_foot, contact.l1, contact.beta_deg);
    const q0 = contactPoint(state.points, state.contact_foot, contact.l1, contact.beta_deg);
    pose = poseFromAnkle(lengths, state.contact_foot, [ank[0] + q0[0] - q[0], ank[1] + q0[1] - q[1]], vank, a, omegas);
  }
  return pose;
}

/** Anatomical joint angles for display (deg): hip and shoulder flexion
 *  (0 = segment along the trunk's downward line), knee and elbow flexion
 *  (0 = straight), ankle as the angle of the hindfoot line from the shank
 *  (P2->P1 against knee->ankle), trunk forward lean from vertical. */
export function jointAngles(state) {
  const foot = state.contact_foot === 'right' ? 'r' : 'l';
  const swing = foot === 'r' ? 'l' : 'r';
  const { angles: a } = anglesOf(state.points, null);
  const norm = (v) => { while (v > 180) v -= 360; while (v <= -180) v += 360; return v; };
  return {
    hip_c: norm(a['thigh_' + foot] - a.trunk + 180),
    knee_c: norm(a['thigh_' + foot] - a['shank_' + foot]),
    ankle_c: norm(a['hindfoot_' + foot] - a['shank_' + foot]),
    hip_s: norm(a['thigh_' + swing] - a.trunk + 180),
    knee_s: norm(a['thigh_' + swing] - a['shank_' + swing]),
    trunk: norm(90 - a.trunk),
    shoulder: norm(a['arm_' + foot] - a.trunk + 180),
    elbow: norm(a['forearm_' + foot] - a['arm_' + foot]),
  };
}

/** World positions of the segment centres of mass of a pose. */
export function segmentComs(points, anthro) {
  const out = [];
  for (const [s, [p, d]] of Object.entries(SEGMENTS)) {
    const P = points[p], D = points[d];
    const L = Math.hypot(D[0] - P[0], D[1] - P[1]);
    const ex = [(D[0] - P[0]) / L, (D[1] - P[1]) / L], ey = [-ex[1], ex[0]];
    const [cx, cy] = anthro[s].com;
    out.push({ s, x: P[0] + cx * ex[0] + cy * ey[0], y: P[1] + cx * ex[1] + cy * ey[1] });
  }
  return out;
}
