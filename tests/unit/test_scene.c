/* The scene (otforce/scene.h): snapshot and commit, readers beside a writer thread,
 * libccd shapes against exact geometry, contacts, and every bad input. */
#include <math.h>
#include <pthread.h>

#include <ccd/ccd.h>

#include "otf_scenes.h"

static void field_at(otf_guidance *g, const double p[3], double force[3], double *potential) {
    OTF_ASSERT_OK(otf_guidance_field(force, potential, g, p));
}

/* Readers see the committed snapshot only: edits count from the next commit on. */
START_TEST(edits_take_effect_at_commit) {
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    otf_guidance *g = otf_test_guidance(scene, NULL);
    const double c[3] = {3, 0, 0}, p[3] = {0, 0, 0}, moved[3] = {100, 0, 0};
    double f[3], u;
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 5, OTF_ROLE_OBSTACLE, c, 2.0));
    field_at(g, p, f, &u);
    ck_assert_double_eq(f[0], 0.0);
    OTF_ASSERT_OK(otf_scene_commit(scene));
    field_at(g, p, f, &u);
    ck_assert(f[0] < 0); /* pushed away from the obstacle at +x */
    OTF_ASSERT_OK(otf_scene_move(scene, 5, moved));
    field_at(g, p, f, &u);
    ck_assert(f[0] < 0);
    OTF_ASSERT_OK(otf_scene_commit(scene));
    field_at(g, p, f, &u);
    ck_assert_double_eq(f[0], 0.0);
    otf_scene_free(scene); /* the guidance keeps the snapshots it reads */
    field_at(g, p, f, &u);
    ck_assert_double_eq(f[0], 0.0);
    otf_guidance_free(g);
}
END_TEST

typedef struct writer_job {
    otf_scene *scene;
    int commits;
    volatile int done;
} writer_job;

static void *camera_thread(void *arg) {
    writer_job *job = (writer_job *)arg;
    otf_test_rng rng = {21};
    int k, i;
    for (k = 0; k < job->commits; ++k) {
        for (i = 0; i < 20; ++i) {
            const double c[3] = {otf_test_uniform(&rng, -10, 10), otf_test_uniform(&rng, -10, 10), 2};
            otf_scene_move(job->scene, 100 + i, c);
        }
        otf_scene_commit(job->scene);
    }
    __atomic_store_n(&job->done, 1, __ATOMIC_SEQ_CST);
    return NULL;
}

/* A camera thread moves obstacles and commits while the haptic thread evaluates: every
 * force stays finite and bounded, and every snapshot is whole. */
START_TEST(haptic_reader_beside_camera_writer) {
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    otf_guidance *g;
    writer_job job;
    pthread_t writer;
    long ticks = 0;
    int i;
    for (i = 0; i < 20; ++i) {
        const double c[3] = {i, 0, 2};
        OTF_ASSERT_OK(otf_scene_add_sphere(scene, 100 + i, OTF_ROLE_OBSTACLE, c, 1.5));
    }
    OTF_ASSERT_OK(otf_scene_commit(scene));
    g = otf_test_guidance(scene, NULL);
    OTF_ASSERT_OK(otf_guidance_engage(g, 0));
    job.scene = scene;
    job.commits = 3000;
    job.done = 0;
    ck_assert_int_eq(pthread_create(&writer, NULL, camera_thread, &job), 0);
    while (!__atomic_load_n(&job.done, __ATOMIC_SEQ_CST) || ticks < 1000) {
        otf_guidance_forces out;
        const double p[3] = {(double)(ticks % 20) - 10, 0.5, 2}, v[3] = {1, 0, 0};
        otf_test_forces_init(&out);
        OTF_ASSERT_OK(otf_guidance_evaluate(&out, g, p, v, 1.0));
        ck_assert(isfinite(out.total_N[0]) && otf_test_norm(out.total_N) <= 2.0);
        ++ticks;
    }
    ck_assert_int_eq(pthread_join(writer, NULL), 0);
    otf_guidance_free(g);
    otf_scene_free(scene);
}
END_TEST

/* The grid only skips objects that cannot reach: over random scenes of spheres, capsules
 * and walls, a grid scene and an unindexed one give the same field everywhere. */
START_TEST(grid_gives_the_unindexed_field) {
    otf_test_rng rng = {25};
    int trial, k;
    for (trial = 0; trial < 20; ++trial) {
        otf_scene *scene[2];
        otf_guidance *g[2];
        otf_scene_options opts;
        int which, i;
        const int count = 10 + (int)(otf_test_next(&rng) % 400);
        for (which = 0; which < 2; ++which) {
            otf_test_rng same = rng; /* both scenes get the same objects */
            const double origin[3] = {0, 0, 0};
            OTF_ASSERT_OK(otf_scene_options_init(&opts, sizeof opts));
            opts.spatial_index = which ? OTF_INDEX_NONE : OTF_INDEX_GRID;
            OTF_ASSERT_OK(otf_scene_new(&scene[which], &opts));
            OTF_ASSERT_OK(otf_scene_add_sphere(scene[which], 1, OTF_ROLE_MOBILE, origin, 1.75));
            OTF_ASSERT_OK(otf_scene_set_trapped(scene[which], 1));
            for (i = 0; i < count; ++i) {
                const double c[3] = {otf_test_uniform(&same, -60, 60), otf_test_uniform(&same, -60, 60),
                                     otf_test_uniform(&same, 0, 4)};
                const double d[3] = {c[0] + otf_test_uniform(&same, -30, 30), c[1], c[2]};
                const double half[3] = {otf_test_uniform(&same, 0.5, 40), 1, 1};
                const uint64_t kind = otf_test_next(&same) % 20;
                if (kind == 0) OTF_ASSERT_OK(otf_scene_add_capsule(scene[which], 10 + i, c, d, 0.5));
                else if (kind == 1) OTF_ASSERT_OK(otf_scene_add_box(scene[which], 10 + i, c, half));
                else OTF_ASSERT_OK(otf_scene_add_sphere(scene[which], 10 + i, OTF_ROLE_OBSTACLE, c,
                                                        otf_test_uniform(&same, 0.5, 3)));
            }
            OTF_ASSERT_OK(otf_scene_commit(scene[which]));
            g[which] = otf_test_guidance(scene[which], NULL);
            if (which) rng = same;
        }
        for (k = 0; k < 2000; ++k) {
            const double p[3] = {otf_test_uniform(&rng, -80, 80), otf_test_uniform(&rng, -80, 80),
                                 otf_test_uniform(&rng, -2, 6)};
            double f0[3], f1[3], u0, u1;
            field_at(g[0], p, f0, &u0);
            field_at(g[1], p, f1, &u1);
            /* The same terms, summed in another order. */
            const double tol = 1e-12 * (otf_test_norm(f1) + 1e-3);
            OTF_REQUIRE(fabs(f0[0] - f1[0]) <= tol && fabs(f0[1] - f1[1]) <= tol &&
                            fabs(f0[2] - f1[2]) <= tol && fabs(u0 - u1) <= 1e-12 * (u1 + 1e-3),
                        "grid (%.17g %g %g) vs every object (%.17g %g %g) at (%g %g %g)", f0[0], f0[1], f0[2],
                        f1[0], f1[1], f1[2], p[0], p[1], p[2]);
        }
        for (which = 0; which < 2; ++which) {
            otf_guidance_free(g[which]);
            otf_scene_free(scene[which]);
        }
    }
}
END_TEST

/* A capsule of zero length is a sphere: its own path must give the sphere's field. */
START_TEST(degenerate_capsule_matches_sphere) {
    otf_test_rng rng = {22};
    const double c[3] = {0, 0, 2};
    otf_scene *exact = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    otf_scene *ccd = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    otf_guidance *ge, *gc;
    int k;
    OTF_ASSERT_OK(otf_scene_add_sphere(exact, 5, OTF_ROLE_OBSTACLE, c, 1.9));
    OTF_ASSERT_OK(otf_scene_add_capsule(ccd, 5, c, c, 1.9));
    OTF_ASSERT_OK(otf_scene_commit(exact));
    OTF_ASSERT_OK(otf_scene_commit(ccd));
    ge = otf_test_guidance(exact, NULL);
    gc = otf_test_guidance(ccd, NULL);
    for (k = 0; k < 5000; ++k) {
        const double p[3] = {otf_test_uniform(&rng, -5, 5), otf_test_uniform(&rng, -5, 5),
                             otf_test_uniform(&rng, -3, 7)};
        double fe[3], fc[3], ue, uc;
        int i;
        field_at(ge, p, fe, &ue);
        field_at(gc, p, fc, &uc);
        for (i = 0; i < 3; ++i)
            ck_assert_msg(fabs(fe[i] - fc[i]) <= 1e-6 * otf_test_norm(fe) + 1e-9,
                          "axis %d: sphere %.9g, capsule %.9g", i, fe[i], fc[i]);
        ck_assert_double_eq_tol(ue, uc, 1e-6 * ue + 1e-12);
    }
    otf_guidance_free(ge);
    otf_guidance_free(gc);
    otf_scene_free(exact);
    otf_scene_free(ccd);
}
END_TEST

/* A box against the point-box distance computed here and the cubic kernel. */
START_TEST(box_field_matches_point_box_distance) {
    otf_test_rng rng = {23};
    const double centre[3] = {0, 0, 0}, half[3] = {3, 1, 2};
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    otf_guidance *g;
    const double r_mm = 1.2 * OTF_TEST_R_TRAPPED / 0.6;
    int k, checked = 0;
    OTF_ASSERT_OK(otf_scene_add_box(scene, 5, centre, half));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    g = otf_test_guidance(scene, NULL);
    for (k = 0; k < 20000; ++k) {
        const double p[3] = {otf_test_uniform(&rng, -6, 6), otf_test_uniform(&rng, -4, 4),
                             otf_test_uniform(&rng, -5, 5)};
        double nearest[3], off[3], f[3], u, g_mm, expected;
        int i, inside = 1;
        for (i = 0; i < 3; ++i) {
            nearest[i] = fmin(fmax(p[i], centre[i] - half[i]), centre[i] + half[i]);
            off[i] = p[i] - nearest[i];
            inside = inside && off[i] == 0;
        }
        if (inside) continue;
        g_mm = otf_test_norm(off) / 0.6;
        field_at(g, p, f, &u);
        expected = g_mm < r_mm ? 3 * (r_mm * r_mm - g_mm * g_mm) / 1200.0 : 0.0;
        ck_assert_msg(fabs(otf_test_norm(f) - expected) <= 1e-12,
                      "at (%g %g %g): |F| %.9g, exact %.9g", p[0], p[1], p[2], otf_test_norm(f), expected);
        if (expected > 0) {
            for (i = 0; i < 3; ++i)
                ck_assert_double_eq_tol(f[i] / expected, off[i] / otf_test_norm(off), 1e-12);
            ++checked;
        }
    }
    ck_assert_int_gt(checked, 1000);
    otf_guidance_free(g);
    otf_scene_free(scene);
}
END_TEST

/* libccd's GJK, an independent implementation of convex intersection, as the oracle for
 * the closed-form contacts: a sphere touches a capsule or box exactly when GJK says the two
 * intersect. */
typedef struct oracle_shape {
    int kind; /* 0 ball, 1 capsule, 2 box */
    double a[3], b[3], r;
} oracle_shape;

static void oracle_support(const void *object, const ccd_vec3_t *dir, ccd_vec3_t *out) {
    const oracle_shape *s = (const oracle_shape *)object;
    double d[3] = {ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir)}, n = otf_test_norm(d);
    int i;
    for (i = 0; i < 3; ++i) d[i] = n > 0 ? d[i] / n : (i == 0);
    for (i = 0; i < 3; ++i) {
        double core = s->a[i];
        if (s->kind == 2) core = s->a[i] + (d[i] >= 0 ? s->b[i] : -s->b[i]);
        out->v[i] = core + s->r * d[i];
    }
    if (s->kind == 1) {
        const double along = (s->b[0] - s->a[0]) * d[0] + (s->b[1] - s->a[1]) * d[1] + (s->b[2] - s->a[2]) * d[2];
        for (i = 0; i < 3; ++i) out->v[i] = (along > 0 ? s->b[i] : s->a[i]) + s->r * d[i];
    }
}

START_TEST(contacts_agree_with_libccd) {
    otf_test_rng rng = {24};
    int k, agree = 0, hits = 0;
    ccd_t ccd;
    CCD_INIT(&ccd);
    ccd.support1 = oracle_support;
    ccd.support2 = oracle_support;
    ccd.max_iterations = 200;
    for (k = 0; k < 4000; ++k) {
        otf_scene *scene = NULL;
        oracle_shape shape, ball;
        int32_t id;
        double depth, normal[3];
        size_t n = 0;
        int i;
        memset(&shape, 0, sizeof shape);
        memset(&ball, 0, sizeof ball);
        shape.kind = 1 + (k & 1);
        for (i = 0; i < 3; ++i) {
            shape.a[i] = otf_test_uniform(&rng, -2, 2);
            shape.b[i] = shape.kind == 2 ? otf_test_uniform(&rng, 0.2, 2) : otf_test_uniform(&rng, -2, 2);
            ball.a[i] = otf_test_uniform(&rng, -3.5, 3.5);
        }
        shape.r = shape.kind == 1 ? otf_test_uniform(&rng, 0.2, 1.5) : 0;
        ball.r = otf_test_uniform(&rng, 0.5, 2);
        OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
        if (shape.kind == 1) OTF_ASSERT_OK(otf_scene_add_capsule(scene, 1, shape.a, shape.b, shape.r));
        else OTF_ASSERT_OK(otf_scene_add_box(scene, 1, shape.a, shape.b));
        OTF_ASSERT_OK(otf_scene_commit(scene));
        OTF_ASSERT_OK(otf_scene_contacts(&id, &depth, normal, 1, &n, scene, ball.a, ball.r));
        /* Leave out near-touching pairs, where either answer is right to rounding. */
        if (n == 1 && depth < 1e-6) { otf_scene_free(scene); continue; }
        if (n == 0) {
            /* Within 1e-6 of touching: libccd hits at r + 1e-6 but not at r - 1e-6. A contact
             * the closed form missed (libccd hits at r - 1e-6 too) is not skipped. */
            int near_touch;
            ball.r += 1e-6;
            near_touch = ccdGJKIntersect(&shape, &ball, &ccd);
            ball.r -= 2e-6;
            near_touch = near_touch && !ccdGJKIntersect(&shape, &ball, &ccd);
            ball.r += 1e-6;
            if (near_touch) { otf_scene_free(scene); continue; }
        }
        ck_assert_msg((n == 1) == (ccdGJKIntersect(&shape, &ball, &ccd) != 0),
                      "kind %d: closed form says %s, libccd disagrees", shape.kind, n ? "contact" : "apart");
        hits += (int)n;
        ++agree;
        otf_scene_free(scene);
    }
    ck_assert_int_gt(agree, 3900);
    ck_assert_int_gt(hits, 800);
}
END_TEST

/* Contacts: exact for every shape; the trapped sphere is never one. */
START_TEST(contacts_report_depth_and_normal) {
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    const double sphere[3] = {3, 0, 0}, a[3] = {0, -2.5, -5}, b[3] = {0, -2.5, 5};
    const double box[3] = {-10, 0, 0}, half[3] = {1, 1, 1}, at[3] = {0, 0, 0};
    int32_t ids[4];
    double depth[4], normal[12];
    size_t n = 99;
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 5, OTF_ROLE_OBSTACLE, sphere, 1.75)); /* 0.5 deep */
    OTF_ASSERT_OK(otf_scene_add_capsule(scene, 6, a, b, 1.0)); /* 0.25 deep */
    OTF_ASSERT_OK(otf_scene_add_box(scene, 7, box, half));      /* far */
    OTF_ASSERT_OK(otf_scene_commit(scene));
    OTF_ASSERT_OK(otf_scene_contacts(ids, depth, normal, 4, &n, scene, at, OTF_TEST_R_TRAPPED));
    ck_assert_uint_eq(n, 2);
    ck_assert_int_eq(ids[0] + ids[1], 11);
    {
        const int s = ids[0] == 5 ? 0 : 1, c = 1 - s;
        ck_assert_double_eq_tol(depth[s], 0.5, 1e-12);
        ck_assert_double_eq_tol(normal[3 * s], -1.0, 1e-12);
        ck_assert_double_eq_tol(depth[c], 0.25, 1e-12);
        ck_assert_double_eq_tol(normal[3 * c + 1], 1.0, 1e-12);
    }
    OTF_ASSERT_FAILS(otf_scene_contacts(ids, depth, normal, 1, &n, scene, at, 1.75), OTF_E_CAPACITY,
                     "capacity");
    otf_scene_free(scene);
}
END_TEST

/* Every bad input: the right code, a message that names the culprit, no change. */
START_TEST(bad_scene_input_is_refused) {
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    const double ok[3] = {1, 2, 3}, nan3[3] = {0, NAN, 0}, far[3] = {2e6, 0, 0};
    const double zero_half[3] = {1, 0, 1};
    const double angles[2] = {0, 90}, bad_angle[1] = {INFINITY};
    double sites[6];
    size_t n;
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 2, OTF_ROLE_ANCHOR, ok, 1.8));
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 2, OTF_ROLE_MOBILE, ok, 1.0), OTF_E_INVALID_ARG, "already");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_TRAPPED, ok, 1.0), OTF_E_INVALID_ARG, "role");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, 9, ok, 1.0), OTF_E_INVALID_ARG, "role");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_MOBILE, nan3, 1.0), OTF_E_INVALID_ARG, "center_um");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_MOBILE, far, 1.0), OTF_E_DOMAIN, "center_um");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_MOBILE, NULL, 1.0), OTF_E_NULL, "center_um");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_MOBILE, ok, 0.0), OTF_E_DOMAIN, "radius_um");
    OTF_ASSERT_FAILS(otf_scene_add_sphere(scene, 3, OTF_ROLE_MOBILE, ok, NAN), OTF_E_INVALID_ARG, "radius_um");
    OTF_ASSERT_FAILS(otf_scene_add_capsule(scene, 3, ok, nan3, 1.0), OTF_E_INVALID_ARG, "end_b_um");
    OTF_ASSERT_FAILS(otf_scene_add_box(scene, 3, ok, zero_half), OTF_E_DOMAIN, "half_extent_um");
    OTF_ASSERT_FAILS(otf_scene_move(scene, 42, ok), OTF_E_INVALID_ARG, "id 42");
    OTF_ASSERT_FAILS(otf_scene_remove(scene, 42), OTF_E_INVALID_ARG, "id 42");
    OTF_ASSERT_FAILS(otf_scene_set_trapped(scene, 2), OTF_E_INVALID_ARG, "anchor");
    OTF_ASSERT_FAILS(otf_scene_set_goal(scene, nan3), OTF_E_INVALID_ARG, "goal_um");
    OTF_ASSERT_FAILS(otf_scene_set_pattern(scene, OTF_TEST_TRAPPED_ID, angles, 2), OTF_E_INVALID_ARG,
                     "not an anchor");
    OTF_ASSERT_FAILS(otf_scene_set_pattern(scene, 2, bad_angle, 1), OTF_E_INVALID_ARG, "angles_deg");
    OTF_ASSERT_FAILS(otf_scene_set_pattern(scene, 2, NULL, 2), OTF_E_NULL, "angles_deg");
    OTF_ASSERT_FAILS(otf_scene_select_site(scene, 0), OTF_E_INVALID_ARG, "no binding pattern");
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 2, angles, 2));
    OTF_ASSERT_FAILS(otf_scene_select_site(scene, 2), OTF_E_INVALID_ARG, "site 2");
    OTF_ASSERT_OK(otf_scene_commit(scene));
    OTF_ASSERT_OK(otf_scene_binding_sites(sites, 2, &n, scene));
    OTF_ASSERT_FAILS(otf_scene_binding_sites(sites, 2, NULL, scene), OTF_E_NULL, "out_count");
    /* Removing the anchor drops the pattern; removing the trapped sphere, the field. */
    OTF_ASSERT_OK(otf_scene_remove(scene, 2));
    OTF_ASSERT_OK(otf_scene_remove(scene, OTF_TEST_TRAPPED_ID));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    OTF_ASSERT_FAILS(otf_scene_binding_sites(sites, 2, &n, scene), OTF_E_INVALID_ARG, "no binding sites");
    {
        char message[128];
        ck_assert_int_gt(otf_scene_last_error_copy(message, sizeof message, scene), 0);
        ck_assert_ptr_nonnull(strstr(message, "binding"));
    }
    OTF_ASSERT_FAILS(otf_scene_commit(NULL), OTF_E_NULL, "scene");
    OTF_ASSERT_FAILS(otf_scene_new(NULL, NULL), OTF_E_NULL, "out");
    {
        otf_scene_options opts;
        otf_scene *other = NULL;
        OTF_ASSERT_OK(otf_scene_options_init(&opts, sizeof opts));
        opts.spatial_index = 3;
        OTF_ASSERT_FAILS(otf_scene_new(&other, &opts), OTF_E_INVALID_ARG, "spatial_index");
        ck_assert_ptr_null(other);
    }
    ck_assert_int_eq(otf_scene_last_error_copy(NULL, 0, NULL), OTF_E_NULL);
    otf_scene_free(NULL);
    otf_scene_free(scene);
}
END_TEST

START_TEST(bad_guidance_input_is_refused) {
    otf_scene *empty = NULL;
    otf_frames *frames = NULL;
    otf_guidance *g = NULL;
    otf_guidance_options opts;
    otf_guidance_forces out;
    const double p[3] = {0, 0, 0}, v[3] = {0, 0, 0}, nan3[3] = {NAN, 0, 0};
    OTF_ASSERT_OK(otf_scene_new(&empty, NULL));
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_FAILS(otf_guidance_new(&g, NULL, frames, NULL), OTF_E_NULL, "scene");
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, NULL, NULL), OTF_E_NULL, "frames");
    OTF_ASSERT_OK(otf_guidance_options_init(&opts, sizeof opts));
    opts.goal_kernel = 5;
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, frames, &opts), OTF_E_INVALID_ARG, "goal_kernel");
    OTF_ASSERT_OK(otf_guidance_options_init(&opts, sizeof opts));
    opts.obstacle_kernel = -1;
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, frames, &opts), OTF_E_INVALID_ARG, "obstacle_kernel");
    OTF_ASSERT_OK(otf_guidance_options_init(&opts, sizeof opts));
    opts.beta_mm2_per_N = 0;
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, frames, &opts), OTF_E_DOMAIN, "beta_mm2_per_N");
    OTF_ASSERT_OK(otf_guidance_options_init(&opts, sizeof opts));
    opts.influence_factor = 0.9;
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, frames, &opts), OTF_E_DOMAIN, "influence_factor");
    OTF_ASSERT_OK(otf_guidance_options_init(&opts, sizeof opts));
    opts.alpha_N_per_mm = NAN;
    OTF_ASSERT_FAILS(otf_guidance_new(&g, empty, frames, &opts), OTF_E_INVALID_ARG, "alpha_N_per_mm");
    ck_assert_ptr_null(g);

    OTF_ASSERT_OK(otf_guidance_new(&g, empty, frames, NULL));
    OTF_ASSERT_OK(otf_guidance_engage(g, 0));
    otf_test_forces_init(&out);
    out.total_N[0] = 99;
    /* No trapped sphere: zero force and a status, never a stale or NaN force. */
    OTF_ASSERT_FAILS(otf_guidance_evaluate(&out, g, p, v, 1), OTF_E_INVALID_ARG, "trapped");
    ck_assert(out.total_N[0] == 0 && out.flags == OTF_GUIDANCE_ZEROED);
    OTF_ASSERT_FAILS(otf_guidance_evaluate(&out, g, nan3, v, 1), OTF_E_INVALID_ARG, "trapped_um");
    OTF_ASSERT_FAILS(otf_guidance_evaluate(&out, g, p, NULL, 1), OTF_E_NULL, "stylus_velocity_mm_s");
    OTF_ASSERT_FAILS(otf_guidance_evaluate(NULL, g, p, v, 1), OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_guidance_evaluate(&out, NULL, p, v, 1), OTF_E_NULL, "guidance");
    ck_assert(out.total_N[0] == 0 && out.flags == OTF_GUIDANCE_ZEROED);
    OTF_ASSERT_FAILS(otf_guidance_engage(g, NAN), OTF_E_INVALID_ARG, "time_s");
    {
        char message[128];
        ck_assert_int_gt(otf_guidance_last_error_copy(message, sizeof message, g), 0);
        ck_assert_ptr_nonnull(strstr(message, "time_s"));
    }
    otf_guidance_free(g);
    otf_guidance_free(NULL);
    otf_frames_free(frames);
    otf_scene_free(empty);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("scene");
    TCase *tc = tcase_create("scene");
    TCase *bad = tcase_create("bad input");
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    tcase_set_timeout(tc, 300); /* 100 times slower there, more on a loaded machine */
#else
    tcase_set_timeout(tc, 60);
#endif
    tcase_add_test(tc, edits_take_effect_at_commit);
    tcase_add_test(tc, haptic_reader_beside_camera_writer);
    tcase_add_test(tc, grid_gives_the_unindexed_field);
    tcase_add_test(tc, degenerate_capsule_matches_sphere);
    tcase_add_test(tc, box_field_matches_point_box_distance);
    tcase_add_test(tc, contacts_agree_with_libccd);
    tcase_add_test(tc, contacts_report_depth_and_normal);
    tcase_add_test(bad, bad_scene_input_is_refused);
    tcase_add_test(bad, bad_guidance_input_is_refused);
    suite_add_tcase(suite, tc);
    suite_add_tcase(suite, bad);
    return otf_test_run(suite);
}
