/* otf_guidance_evaluate_flat(), the struct-free tick for LabVIEW (bindings/labview): the
 * same numbers as otf_guidance_evaluate() over random points, the zero-force safety rule,
 * and every bad-input path. */
#include <math.h>

#include "otf_scenes.h"

static otf_scene *binding_scene(void) {
    otf_scene *scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    const double anchor[3] = {10, 10, 2}, obstacle[3] = {16, 12, 2};
    const double angles[2] = {30.0, 200.0};
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 5, OTF_ROLE_ANCHOR, anchor, OTF_TEST_R_ANCHOR));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 6, OTF_ROLE_OBSTACLE, obstacle, 1.8));
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 5, angles, 2));
    OTF_ASSERT_OK(otf_scene_select_site(scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    return scene;
}

static void expect_same(const double *flat, uint32_t flags, const otf_guidance_forces *f) {
    int i;
    for (i = 0; i < 3; ++i) {
        OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_TOTAL + i] == f->total_N[i], "total %d", i);
        OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_FIELD + i] == f->field_N[i], "field %d", i);
        OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_FIXTURE + i] == f->fixture_N[i], "fixture %d", i);
        OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_DRAG + i] == f->drag_N[i], "drag %d", i);
    }
    OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_POTENTIAL] == f->potential_N_mm, "potential");
    OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_RAMP] == f->ramp, "ramp");
    OTF_REQUIRE(flat[OTF_GUIDANCE_FLAT_UNSATURATED] == f->unsaturated_N, "unsaturated");
    OTF_REQUIRE(flags == f->flags, "flags %u, not %u", flags, f->flags);
}

/* Every part, every flag, at random points and velocities, during and after the ramp. */
START_TEST(flat_equals_struct) {
    otf_scene *scene = binding_scene();
    otf_guidance *a = otf_test_guidance(scene, NULL), *b = otf_test_guidance(scene, NULL);
    otf_test_rng rng = {81};
    uint32_t seen = 0;
    int k;
    OTF_ASSERT_OK(otf_guidance_engage(a, 0.0));
    OTF_ASSERT_OK(otf_guidance_engage(b, 0.0));
    for (k = 0; k < 20000; ++k) {
        const double p[3] = {otf_test_uniform(&rng, 2, 20), otf_test_uniform(&rng, 2, 20),
                             otf_test_uniform(&rng, 0.5, 3.5)};
        const double v[3] = {otf_test_uniform(&rng, -200, 200), otf_test_uniform(&rng, -200, 200),
                             otf_test_uniform(&rng, -50, 50)};
        const double t = otf_test_uniform(&rng, 0.0, 1.0);
        double flat[OTF_GUIDANCE_FLAT_COUNT];
        uint32_t flags = 99;
        otf_guidance_forces f;
        otf_test_forces_init(&f);
        OTF_REQUIRE(otf_guidance_evaluate(&f, a, p, v, t) == OTF_OK, "%s", otf_last_error());
        OTF_REQUIRE(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, b, p, v, t) ==
                        OTF_OK, "%s", otf_last_error());
        expect_same(flat, flags, &f);
        seen |= flags;
    }
    ck_assert_msg(seen == (OTF_GUIDANCE_SATURATED | OTF_GUIDANCE_FIXTURE_ACTIVE | OTF_GUIDANCE_CONTACT),
                  "the points cover saturation, the fixture and contact (flags seen: %u)", seen);
    otf_guidance_free(a);
    otf_guidance_free(b);
    otf_scene_free(scene);
}
END_TEST

START_TEST(flat_bad_input) {
    otf_scene *scene = binding_scene();
    otf_guidance *g = otf_test_guidance(scene, NULL);
    const double p[3] = {12, 12, 2}, v[3] = {0, 0, 0}, bad[3] = {12, NAN, 2};
    double flat[OTF_GUIDANCE_FLAT_COUNT + 1];
    char message[256];
    uint32_t flags = 77;
    int i;
    OTF_ASSERT_OK(otf_guidance_engage(g, 0.0));
    /* Refused inputs give zeros and OTF_GUIDANCE_ZEROED, never a stale or NaN force. */
    for (i = 0; i <= OTF_GUIDANCE_FLAT_COUNT; ++i) flat[i] = 5.0;
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, g, bad, v, 1.0),
                     OTF_E_INVALID_ARG, "otf_guidance_evaluate_flat: trapped_um");
    for (i = 0; i < OTF_GUIDANCE_FLAT_COUNT; ++i) ck_assert(flat[i] == 0.0);
    ck_assert(flat[OTF_GUIDANCE_FLAT_COUNT] == 5.0); /* nothing past the count */
    ck_assert_uint_eq(flags, OTF_GUIDANCE_ZEROED);
    /* The handle keeps the message for a caller on another thread (LabVIEW). */
    ck_assert_int_gt(otf_guidance_last_error_copy(message, sizeof message, g), 0);
    ck_assert_ptr_nonnull(strstr(message, "otf_guidance_evaluate_flat: trapped_um"));
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, g, p, v, NAN),
                     OTF_E_INVALID_ARG, "time_s");
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, g, p, NULL, 1.0),
                     OTF_E_NULL, "stylus_velocity_mm_s");
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, NULL, p, v, 1.0),
                     OTF_E_NULL, "guidance");
    ck_assert_uint_eq(flags, OTF_GUIDANCE_ZEROED);
    /* Too small or missing outputs: nothing written. */
    flat[0] = 5.0;
    flags = 77;
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT - 1, &flags, g, p, v, 1.0),
                     OTF_E_CAPACITY, "out_capacity is 14");
    ck_assert(flat[0] == 5.0 && flags == 77);
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(NULL, OTF_GUIDANCE_FLAT_COUNT, &flags, g, p, v, 1.0),
                     OTF_E_NULL, "out_values");
    OTF_ASSERT_FAILS(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, NULL, g, p, v, 1.0),
                     OTF_E_NULL, "out_flags");
    ck_assert(flat[0] == 5.0);
    /* And a good tick afterwards is whole again. */
    OTF_ASSERT_OK(otf_guidance_evaluate_flat(flat, OTF_GUIDANCE_FLAT_COUNT, &flags, g, p, v, 1.0));
    ck_assert(flat[OTF_GUIDANCE_FLAT_RAMP] == 1.0 && (flags & OTF_GUIDANCE_ZEROED) == 0);
    otf_guidance_free(g);
    otf_scene_free(scene);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("guidance_flat");
    TCase *tc = tcase_create("flat");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, flat_equals_struct);
    tcase_add_test(tc, flat_bad_input);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
