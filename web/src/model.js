// model.js: the runner model as the front end needs it (shared spec model.md):
// the 13 point and 12 segment names, Table 4, the default sole, strike-index
// patterns, the built-in RFS / FFS example states, the closed lists, the
// constants and the input limits (all from the server's GET /api/v1/model:
// setModel), poses built from segment angles (the
// reference posture), and joint rotations for the what-if page. Pure
// functions, no DOM, no network. Units: m, kg, s, rad (degrees only where a
// name says _deg).

// names of the 13 points and of the 12 segments (segment: [proximal, distal])
// and the model variants: filled by setModel from the server
export const POINTS = [];
export const SEGMENTS = {};
export const SEGMENT_NAMES = [];

export const VARIANTS = [];
// each variant's name with its segments and degrees of freedom, from the
// core's structure (GET /model variant_structure): "hat (12 segments, 9 DOF)"
export const VARIANT_LABEL = {};

// The core's model comes from the server (GET /api/v1/model, set once by
// main.js before any page renders; the unit tests take `strikelab model`):
// Table 4 and the subject it describes, the default sole, the pattern
// boundaries and the built-in touchdown postures. Nothing here is a copy.
export let TABLE4 = {}; // {segment: {length, com: [x, y], mass, inertia}}
export let TABLE4_MASS = NaN;
export let TABLE4_HEIGHT = NaN;
// nominal SI ranges of the patterns (model.md) for shading the SI plots
export let PATTERN_RANGES = {};
export let EXAMPLE_NAMES = [];
let PATTERNS = []; // [{pattern, si_from, si_below}] in SI order
let POSTURES = {};
let SOLE = null, SOLE_HINDFOOT = NaN; // the default left sole and its hindfoot length
let loaded = false;
// the server's closed lists, constants, input limits and complete-strike
// rule (GET /api/v1/model: lists, constants, limits, complete_strike; the
// core's strikelab/lists.h, strikelab/constants.h and the server's
// input_limits.h), so no page keeps a copy: filled by setModel
export const LISTS = {};
export const CONSTANTS = {};
export const LIMITS = {};
export const COMPLETE_STRIKE = {};
const refill = (dst, src) => {
  for (const k of Object.keys(dst)) delete dst[k];
  Object.assign(dst, JSON.parse(JSON.stringify(src || {})));
};

const copy = (v) => JSON.parse(JSON.stringify(v));

/** Take the server's model (the body of GET /api/v1/model). */
export function setModel(m) {
  POINTS.splice(0, POINTS.length, ...m.points);
  for (const k of Object.keys(SEGMENTS)) delete SEGMENTS[k];
  for (const [s, e] of Object.entries(m.segments)) SEGMENTS[s] = [e.proximal, e.distal];
  SEGMENT_NAMES.splice(0, SEGMENT_NAMES.length, ...Object.keys(SEGMENTS));
  VARIANTS.splice(0, VARIANTS.length, ...m.variants);
  for (const k of Object.keys(VARIANT_LABEL)) delete VARIANT_LABEL[k];
  for (const v of m.variants) {
    const st = m.variant_structure && m.variant_structure[v];
    VARIANT_LABEL[v] = st ? `${v} (${st.segments} segments, ${st.dof} DOF)` : v;
  }
  TABLE4 = copy(m.table4.segments);
  TABLE4_MASS = m.table4.subject_mass;
  TABLE4_HEIGHT = m.table4.subject_height;
  PATTERNS = m.patterns.map((p) => ({ ...p }));
  PATTERN_RANGES = Object.fromEntries(m.patterns.map((p) => [p.pattern, [...p.range]]));
  POSTURES = Object.fromEntries(m.postures.map((p) => [p.name, copy(p)]));
  EXAMPLE_NAMES = m.postures.map((p) => p.name);
  SOLE = copy(m.sole.left);
  SOLE_HINDFOOT = m.table4.segments.hindfoot_l.length;
  refill(LISTS, m.lists);
  refill(CONSTANTS, m.constants);
  refill(LIMITS, m.limits);
  refill(COMPLETE_STRIKE, m.complete_strike);
  loaded = true;
}
export const modelLoaded = () => loaded;

/** The patterns' names in SI order (RFS, MFS, FFS, the server's). */
export const patternNames = () => PATTERNS.map((p) => p.pattern);
/** The first and the last pattern (RFS and FFS): the pair the pages compare
 *  and whose nominal SI ranges they shade. */
export const extremePatterns = () => (PATTERNS.length ? [PATTERNS[0].pattern, PATTERNS[PATTERNS.length - 1].pattern] : []);
/** The strike index a state without one starts at: the first built-in
 *  posture's (the RFS example). */
export const defaultStrikeIndex = () => (EXAMPLE_NAMES.length ? POSTURES[EXAMPLE_NAMES[0]].strike_index : NaN);

/** The default table as {segment: {length, com: [x, y], mass, inertia}}. */
export function defaultAnthropometrics() {
  return copy(TABLE4);
}

/** Table 4 scaled to a subject (model.md): masses by mass, lengths and COM
 *  by height, inertias by (mass ratio)(length ratio)^2. */
export function scaledAnthropometrics(mass, height) {
  const km = mass / TABLE4_MASS, kl = height / TABLE4_HEIGHT;
  const out = {};
  for (const [s, { length: L, com: [cx, cy], mass: m, inertia: I }] of Object.entries(TABLE4)) {
    out[s] = { length: L * kl, com: [cx * kl, cy * kl], mass: m * km, inertia: I * km * kl * kl };
  }
  return out;
}

export const sumMass = (anthro) => Object.values(anthro).reduce((a, s) => a + s.mass, 0);

/** The default sole (model.md) of a hindfoot of length L, in the hindfoot
 *  frame: the core's default sole (the server's, for Table 4's left
 *  hindfoot) scaled by L, as the core scales it. Returns {heel, toe} (m). */
export function defaultSole(L) {
  const k = L / SOLE_HINDFOOT;
  return { heel: [SOLE.heel[0] * k, SOLE.heel[1] * k], toe: [SOLE.toe[0] * k, SOLE.toe[1] * k] };
}

/** Contact point of a given SI in the hindfoot frame, and its (l1, beta_deg). */
export function contactFromSI(sole, si) {
  const q = [sole.heel[0] + si * (sole.toe[0] - sole.heel[0]), sole.heel[1] + si * (sole.toe[1] - sole.heel[1])];
  return { q, l1: Math.hypot(q[0], q[1]), beta_deg: -Math.atan2(q[1], q[0]) * 180 / Math.PI };
}

/** The pattern of an SI as the core classifies it (si_from <= si < si_below;
 *  the last pattern takes SI 1 too). */
export function patternOfSI(si) {
  if (si == null || !Number.isFinite(si) || !PATTERNS.length) return null;
  for (const p of PATTERNS) if (si < p.si_below) return p.pattern;
  return PATTERNS[PATTERNS.length - 1].pattern;
}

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

/** A built-in example (the core's touchdown postures, docs/postures.md):
 *  {points, velocities, contact_foot, strike_index, label} for Table 4,
 *  left foot in contact, rigid-body consistent. */
export function exampleState(name) {
  const e = POSTURES[name];
  if (!e) throw new Error(`no built-in posture ${name}`);
  return { points: copy(e.points), velocities: copy(e.velocities), contact_foot: e.contact_foot, strike_index: e.strike_index, label: name };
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
