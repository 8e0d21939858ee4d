/* lists.h: the closed lists of strikelab, each defined here once as an
 * X-macro of (enum constant, name): the model variants, the strike
 * statuses, the SI sources, the gaits, the event sources, the plausibility
 * gates and the joint-centre methods. The enums stay in their headers
 * (pipeline.h, gates.h, jc.h: include the one you use); the core's *_name
 * functions, the server's tables and GET /api/v1/model ("lists",
 * server/model_json.c) expand these macros, and server/openapi.py parses
 * them for its enums, so keep one X(SL_CONSTANT, "name") per line.
 *
 * Use: #define ROW(id, name) [id] = name,
 *      static const char *const names[] = {SL_LIST_VARIANT(ROW)};
 * or SL_LIST_AT below, which is that ROW. */
#ifndef SL_LISTS_H
#define SL_LISTS_H

/* a designated initialiser of a name table indexed by the enum */
#define SL_LIST_AT(id, name) [id] = name,
/* the names as one string literal, each after a space: for messages,
 * "model must be one of:" SL_LIST_VARIANT(SL_LIST_WORD) */
#define SL_LIST_WORD(id, name) " " name

/* enum sl_pipe_variant (pipeline.h): the five built-in model variants */
#define SL_LIST_VARIANT(X)                                                                         \
    X(SL_PV_FULL, "full")                                                                          \
    X(SL_PV_HAT, "hat")                                                                            \
    X(SL_PV_4SEG, "4seg")                                                                          \
    X(SL_PV_3SEG, "3seg")                                                                          \
    X(SL_PV_2SEG, "2seg")

/* enum sl_strike_status (pipeline.h) */
#define SL_LIST_STRIKE_STATUS(X)                                                                   \
    X(SL_STRIKE_OK, "ok")                                                                          \
    X(SL_STRIKE_NO_SI, "no_si")                                                                    \
    X(SL_STRIKE_OFF_PLATE, "off_plate")                                                            \
    X(SL_STRIKE_GAP, "gap")                                                                        \
    X(SL_STRIKE_EDGE, "edge")                                                                      \
    X(SL_STRIKE_NO_KINEMATICS, "no_kinematics")                                                    \
    X(SL_STRIKE_FOOT_UNKNOWN, "foot_unknown")                                                      \
    X(SL_STRIKE_MODEL, "model")                                                                    \
    X(SL_STRIKE_WALKING, "walking")                                                                \
    X(SL_STRIKE_IMPLAUSIBLE, "implausible")

/* enum sl_si_source (pipeline.h): where a strike's SI comes from */
#define SL_LIST_SI_SOURCE(X)                                                                       \
    X(SL_SI_NONE, "none")                                                                          \
    X(SL_SI_COP, "cop")                                                                            \
    X(SL_SI_STATED, "stated")                                                                      \
    X(SL_SI_FSA_STATIC, "fsa_static")                                                              \
    X(SL_SI_FSA_TRIAL, "fsa_trial")

/* enum sl_gait (pipeline.h) */
#define SL_LIST_GAIT(X)                                                                            \
    X(SL_GAIT_UNKNOWN, "unknown")                                                                  \
    X(SL_GAIT_RUNNING, "running")                                                                  \
    X(SL_GAIT_WALKING, "walking")

/* enum sl_event_source (pipeline.h): what found a strike's onset (file: the
 * file's own Foot Strike event, for a strike off the plates) */
#define SL_LIST_EVENT_SOURCE(X)                                                                    \
    X(SL_EV_FORCE, "force")                                                                        \
    X(SL_EV_KINEMATIC, "kinematic")                                                                \
    X(SL_EV_FILE, "file")

/* enum sl_gate (gates.h): the plausibility gates */
#define SL_LIST_GATE(X)                                                                            \
    X(SL_GATE_NOT_RUNNING, "not_running")                                                          \
    X(SL_GATE_VERTICAL_AXIS, "vertical_axis")                                                      \
    X(SL_GATE_BELOW_GROUND, "below_ground")                                                        \
    X(SL_GATE_MOVING_AWAY, "moving_away")                                                          \
    X(SL_GATE_SEGMENT_LENGTHS, "segment_lengths")                                                  \
    X(SL_GATE_STANCE_TIME, "stance_time")                                                          \
    X(SL_GATE_PEAK_FORCE, "peak_force")                                                            \
    X(SL_GATE_NEGATIVE_IMPULSE, "negative_impulse")                                                \
    X(SL_GATE_VELOCITY_UNRESOLVED, "velocity_unresolved")

/* enum sl_jc_method (jc.h): how a model point was obtained */
#define SL_LIST_JC_METHOD(X)                                                                       \
    X(SL_JC_MISSING, "missing")                                                                    \
    X(SL_JC_MARKER, "marker")                                                                      \
    X(SL_JC_LANDMARKS, "landmarks")                                                                \
    X(SL_JC_REGRESSION, "regression")                                                              \
    X(SL_JC_STATIC, "static")                                                                      \
    X(SL_JC_FUNCTIONAL, "functional")                                                              \
    X(SL_JC_ESTIMATED, "estimated")

/* enum sl_map_kind (pipeline.h): the methods of a marker map's point, as a
 * user map writes them (docs/pipeline.md "User maps"; server/map_json.c
 * parses and writes them from this table, GET /model lists.map_methods
 * gives it to the web's editor): X(kind, name, key, only, slots, offset,
 * title). key: the JSON key whose value is name ("method", "regression";
 * "" for the bare label or list of labels); only: the model points the
 * method applies to, space separated ("" any); slots: the labels in order,
 * "field:slot:min:max" comma separated (field the JSON key of the list;
 * the parser checks the counts, map_json.c; the functional shoulder takes
 * the two acromia, then the left and the right elbows); offset: takes offset_mm;
 * title: the method in words. */
#define SL_LIST_MAP_METHOD(X)                                                                      \
    X(SL_MAP_MEAN, "marker", "", "", "labels:marker:1:10", 0, "marker (mean of labels)")           \
    X(SL_MAP_LANDMARKS, "landmarks", "method", "", "labels:lateral:1:1,labels:medial:1:1", 0,     \
      "landmarks (medial/lateral midpoint)")                                                       \
    X(SL_MAP_LATERAL_OFFSET, "lateral_offset", "method", "",                                       \
      "labels:lateral:1:1,labels:toward:1:1", 1, "lateral marker + offset")                        \
    X(SL_MAP_HIP_HARRINGTON, "harrington2007", "regression", "hip",                                \
      "labels:LASI:1:1,labels:RASI:1:1,labels:posterior:1:2", 0, "regression: Harrington 2007")    \
    X(SL_MAP_HIP_BELL, "bell1990", "regression", "hip",                                            \
      "labels:LASI:1:1,labels:RASI:1:1,labels:posterior:1:2", 0, "regression: Bell 1990")          \
    X(SL_MAP_SHOULDER_RAB, "rab2002", "regression", "shoulder",                                    \
      "labels:left acromion:1:1,labels:right acromion:1:1", 0, "regression: Rab 2002")             \
    X(SL_MAP_STATIC, "static", "method", "", "landmarks:landmark:1:2,cluster:cluster:3:6", 0,      \
      "static (calibrated landmark)")                                                              \
    X(SL_MAP_FUNCTIONAL, "functional", "method", "", "proximal:proximal:3:6,distal:distal:3:6", 0, \
      "functional (SCoRE)")                                                                        \
    X(SL_MAP_ESTIMATED, "estimated", "method", "head hand_r hand_l", "", 0,                        \
      "estimated from the trunk / arm")

/* The quantities of a strike the analyses, figures and exports use, in
 * this order: X(name, uses_si, uses_velocity, force). uses_si: depends on
 * the strike index (the model's indicators at the contact point, and the
 * SI itself); uses_velocity: on the pre-impact velocities; force: a force
 * index (needs a plate). */
#define SL_LIST_QUANTITY(X)                                                                        \
    X("T", 0, 1, 0)                                                                                \
    X("Tc", 1, 1, 0)                                                                               \
    X("xi", 1, 1, 0)                                                                               \
    X("m_eff", 1, 0, 0)                                                                            \
    X("chi", 1, 0, 0)                                                                              \
    X("mu_c", 1, 1, 0)                                                                             \
    X("Tc_tilde", 1, 1, 0)                                                                         \
    X("si", 1, 0, 0)                                                                               \
    X("F_imp", 0, 0, 1)                                                                            \
    X("loading_rate", 0, 0, 1)                                                                     \
    X("avg_loading_rate", 0, 0, 1)                                                                 \
    X("stance_time", 0, 0, 1)                                                                      \
    X("active_peak", 0, 0, 1)

#endif
