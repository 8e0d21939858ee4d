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

    /* breadth-first over points: queue holds tree indices whose far point
     * has not been expanded yet; the root is expanded first */
    int queue_point[SL_MAX_POINT], head = 0, tail = 0;
    queue_point[tail++] = root_point;
    while (head < tail) {
        int p = queue_point[head++];
        for (int s = 0; s < m->nseg; s++) {
            if (!((v->kept >> s) & 1u) || t->tree_of_seg[s] >= 0)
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
    int label_of_group[SL_MAX_SEG];
    t->ngroup = 0;
    for (int i = 0; i < t->nseg; i++) {
        int label = v->group[t->seg[i]], g;
        for (g = 0; g < t->ngroup; g++)
            if (label_of_group[g] == label)
                break;
        if (g == t->ngroup)
            label_of_group[t->ngroup++] = label;
        t->group_of[i] = g;
    }
    t->ndof = 2 + t->ngroup;
    return SL_OK;
}
