/* tree.c: root the segment graph of a model variant at one point.
 *
 * The kept segments are visited breadth-first from the root point, so a
 * parent always precedes its children; each segment records the point on
 * the root side (near) and the one away from it (far), and whether that
 * walk runs against its anatomical proximal -> distal direction. */
#include "strikelab/model.h"

#include <string.h>

int sl_tree_build(sl_tree *t, const sl_model *m, const sl_variant *v, int root_point,
                  sl_error *err) {
    memset(t, 0, sizeof *t);
    if (root_point < 0 || root_point >= m->npoint)
        return sl_error_set(err, SL_EINVAL, "root", "root point %d is not in the model",
                            root_point);
    int visited[SL_MAX_POINT] = {0};
    int owner[SL_MAX_POINT]; /* tree index of the segment whose far point this is */
    for (int i = 0; i < SL_MAX_POINT; i++)
        owner[i] = -1;
    for (int s = 0; s < SL_MAX_SEG; s++)
        t->tree_of_seg[s] = -1;
    t->root_point = root_point;
    visited[root_point] = 1;

    int nkept = 0;
    for (int s = 0; s < m->nseg; s++)
        nkept += (v->kept >> s) & 1u;
    if (nkept == 0)
        return sl_error_set(err, SL_EINVAL, "segments", "the model variant keeps no segment");

    /* incidence: the kept segments at each point */
    int ninc[SL_MAX_POINT] = {0}, inc[SL_MAX_POINT][SL_MAX_SEG];
    for (int s = 0; s < m->nseg; s++) {
        if (!((v->kept >> s) & 1u))
            continue;
        int a = m->proximal[s], b = m->distal[s];
        if (a < 0 || b < 0 || a >= m->npoint || b >= m->npoint || a == b)
            return sl_error_set(err, SL_EINVAL, "segments",
                                "segment %s needs two distinct points of the model",
                                m->seg_name[s]);
        inc[a][ninc[a]++] = s;
        inc[b][ninc[b]++] = s;
    }

    /* breadth-first over points from the root, so parents precede children */
    int queue_point[SL_MAX_POINT], head = 0, tail = 0;
    queue_point[tail++] = root_point;
    while (head < tail) {
        int p = queue_point[head++];
        for (int k = 0; k < ninc[p]; k++) {
            int s = inc[p][k];
            if (t->tree_of_seg[s] >= 0)
                continue;
            int near, far, rev;
            if (m->proximal[s] == p) {
                near = p, far = m->distal[s], rev = 0;
            } else if (m->distal[s] == p) {
                near = p, far = m->proximal[s], rev = 1;
            } else {
                continue;
            }
            if (visited[far])
                return sl_error_set(err, SL_EINVAL, "segments",
                                    "segment %s closes a loop: the model must be a tree",
                                    m->seg_name[s]);
            int i = t->nseg++;
            t->seg[i] = s;
            t->near_point[i] = near;
            t->far_point[i] = far;
            t->reversed[i] = rev;
            t->parent[i] = owner[near];
            t->tree_of_seg[s] = i;
            visited[far] = 1;
            owner[far] = i;
            queue_point[tail++] = far;
        }
    }
    if (t->nseg != nkept) {
        for (int s = 0; s < m->nseg; s++)
            if (((v->kept >> s) & 1u) && t->tree_of_seg[s] < 0)
                return sl_error_set(err, SL_EINVAL, "segments",
                                    "segment %s is not connected to the contact foot through "
                                    "the kept segments",
                                    m->seg_name[s]);
    }
    t->nq = 2 + t->nseg;

    /* locked joints: one reduced angle per weld group, numbered in tree order */
    int group_of_label[SL_MAX_SEG];
    for (int k = 0; k < SL_MAX_SEG; k++)
        group_of_label[k] = -1;
    t->ngroup = 0;
    for (int i = 0; i < t->nseg; i++) {
        int label = v->group[t->seg[i]];
        if (label < 0 || label >= SL_MAX_SEG)
            return sl_error_set(err, SL_EINVAL, "locked", "weld label %d out of range", label);
        if (group_of_label[label] < 0)
            group_of_label[label] = t->ngroup++;
        t->group_of[i] = group_of_label[label];
        t->red_col[2 + i] = 2 + t->group_of[i];
    }
    t->red_col[0] = 0;
    t->red_col[1] = 1;
    /* a group hangs from the group of the parent of its first (topmost)
     * segment; welds join segments sharing a point, so that is unique */
    for (int g = 0; g < t->ngroup; g++)
        t->group_parent[g] = -2;
    for (int i = 0; i < t->nseg; i++) {
        int g = t->group_of[i], pi = t->parent[i];
        if (pi >= 0 && t->group_of[pi] == g)
            continue;
        int pg = pi < 0 ? -1 : t->group_of[pi];
        if (t->group_parent[g] == -2)
            t->group_parent[g] = pg;
        else if (t->group_parent[g] != pg)
            return sl_error_set(err, SL_EINVAL, "locked",
                                "locked segments must form one connected rigid body");
    }
    t->ndof = 2 + t->ngroup;
    int parent[SL_MAX_DOF];
    parent[0] = -1;
    parent[1] = 0;
    for (int g = 0; g < t->ngroup; g++)
        parent[2 + g] = t->group_parent[g] < 0 ? 1 : 2 + t->group_parent[g];
    sl_dof_tree_init(&t->dof, parent, t->ndof);

    /* subtree masses leaf to root (children follow parents), then each
     * segment's constants of the mass matrix (inertia.c) */
    double sub_mass[SL_MAX_SEG];
    for (int i = 0; i < t->nseg; i++)
        sub_mass[i] = m->seg[t->seg[i]].mass;
    for (int i = t->nseg - 1; i >= 0; i--)
        if (t->parent[i] >= 0)
            sub_mass[t->parent[i]] += sub_mass[i];
    t->total_mass = 0.0;
    for (int i = 0; i < t->nseg; i++) {
        const sl_segment_params *sp = &m->seg[t->seg[i]];
        double L = t->reversed[i] ? -sp->length : sp->length;
        double cx = sp->com[0] - (t->reversed[i] ? sp->length : 0.0), cy = sp->com[1];
        double m_out = sub_mass[i] - sp->mass;
        t->seg_len[i] = L;
        t->seg_h[i][0] = sp->mass * cx + m_out * L;
        t->seg_h[i][1] = sp->mass * cy;
        t->seg_jj[i] =
            sp->inertia + sp->mass * (cx * cx + cy * cy) + m_out * sp->length * sp->length;
        if (t->parent[i] < 0)
            t->total_mass += sub_mass[i];
    }
    return SL_OK;
}
