/* Option structs only grow (common.h). A client compiled against an older header passes
 * a smaller struct; one compiled against a newer header passes a larger one. Both must
 * work, and nothing outside the client's struct may be touched. */
#include <math.h>

#include "otf_test.h"

/* otf_frames_options as an older header declared it, before display_N_per_pN. */
typedef struct older_frames_options {
    uint32_t struct_size;
    double pixel_size_um;
    double image_px_per_haptic_mm;
} older_frames_options;

/* ...and as a newer header might, with a field this library does not know. */
typedef struct newer_frames_options {
    otf_frames_options known;
    double future_field;
} newer_frames_options;

/* An older struct followed by bytes that belong to someone else. */
typedef struct guarded_older {
    older_frames_options options;
    unsigned char guard[32];
} guarded_older;

static void assert_guard_intact(const guarded_older *g) {
    size_t i;
    for (i = 0; i < sizeof g->guard; ++i) ck_assert_uint_eq(g->guard[i], 0xA5);
}

START_TEST(older_struct_gets_defaults_for_the_rest) {
    guarded_older g;
    otf_frames *frames = NULL;
    double force_N = 0, scale = 0;
    memset(g.guard, 0xA5, sizeof g.guard);
    OTF_ASSERT_OK(otf_frames_options_init((otf_frames_options *)&g.options, sizeof g.options));
    assert_guard_intact(&g);
    ck_assert_uint_eq(g.options.struct_size, sizeof g.options);
    ck_assert_double_eq(g.options.pixel_size_um, 0.2);
    g.options.pixel_size_um = 0.1;
    OTF_ASSERT_OK(otf_frames_new(&frames, (const otf_frames_options *)&g.options));
    OTF_ASSERT_OK(otf_frames_scale(&scale, frames, OTF_FRAME_HAPTIC_MM, OTF_FRAME_SAMPLE_UM));
    ck_assert_double_eq_tol(scale, 0.3, 1e-15);
    OTF_ASSERT_OK(otf_frames_display_force(&force_N, frames, 1.0));
    ck_assert_double_eq(force_N, 0.6); /* the default of the field the client lacks */
    g.options.pixel_size_um = -1;
    OTF_ASSERT_OK(otf_frames_get_options((otf_frames_options *)&g.options, frames));
    ck_assert_double_eq(g.options.pixel_size_um, 0.1);
    assert_guard_intact(&g);
    otf_frames_free(frames);
}
END_TEST

START_TEST(newer_struct_with_zero_tail_is_accepted) {
    newer_frames_options newer;
    otf_frames *frames = NULL;
    memset(&newer, 0x5A, sizeof newer);
    OTF_ASSERT_OK(otf_frames_options_init((otf_frames_options *)&newer, sizeof newer));
    ck_assert_uint_eq(newer.known.struct_size, sizeof newer);
    ck_assert_double_eq(newer.future_field, 0.0); /* init zeroes what it does not know */
    OTF_ASSERT_OK(otf_frames_new(&frames, (const otf_frames_options *)&newer));
    otf_frames_free(frames);
}
END_TEST

START_TEST(newer_struct_with_unknown_field_set_is_refused) {
    newer_frames_options newer;
    otf_frames *frames = NULL;
    OTF_ASSERT_OK(otf_frames_options_init((otf_frames_options *)&newer, sizeof newer));
    newer.future_field = 1.0;
    OTF_ASSERT_FAILS(otf_frames_new(&frames, (const otf_frames_options *)&newer),
                     OTF_E_STRUCT_SIZE, "unknown");
    ck_assert_ptr_null(frames);
}
END_TEST

/* A struct_size that ends inside a field, or is 0, is not any header's struct. */
START_TEST(struct_size_inside_a_field_is_refused) {
    const uint32_t bad_sizes[] = {0, 2, 12, 20, 28};
    otf_frames_options options;
    otf_frames *frames = NULL;
    size_t i;
    for (i = 0; i < sizeof bad_sizes / sizeof bad_sizes[0]; ++i) {
        OTF_ASSERT_OK(otf_frames_options_init(&options, sizeof options));
        options.struct_size = bad_sizes[i];
        OTF_ASSERT_FAILS(otf_frames_new(&frames, &options), OTF_E_STRUCT_SIZE, "struct_size");
        ck_assert_ptr_null(frames);
        OTF_ASSERT_FAILS(otf_frames_options_init(&options, bad_sizes[i]), OTF_E_STRUCT_SIZE,
                         "struct_size");
    }
}
END_TEST

int main(void) {
    Suite *suite = suite_create("option structs");
    TCase *tc = tcase_create("struct_size");
    tcase_add_test(tc, older_struct_gets_defaults_for_the_rest);
    tcase_add_test(tc, newer_struct_with_zero_tail_is_accepted);
    tcase_add_test(tc, newer_struct_with_unknown_field_set_is_refused);
    tcase_add_test(tc, struct_size_inside_a_field_is_refused);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
