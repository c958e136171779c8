/* The conventions of otforce/common.h: status names, versions, and error messages that
 * stay with their thread and their handle. */
#include <pthread.h>
#include <stdio.h>

#include "otf_test.h"

static const int all_statuses[] = {OTF_OK,          OTF_E_NULL,     OTF_E_INVALID_ARG,
                                   OTF_E_DOMAIN,    OTF_E_STRUCT_SIZE, OTF_E_CAPACITY,
                                   OTF_E_NO_MEMORY, OTF_E_INTERNAL,
                                   OTF_E_TIMEOUT,   OTF_E_PROTOCOL, OTF_E_DEVICE,
                                   OTF_E_DISCONNECTED, OTF_E_STALLED, OTF_E_FAULTED,
                                   OTF_E_IO,        OTF_E_END_OF_STREAM};
#define N_STATUSES ((int)(sizeof all_statuses / sizeof all_statuses[0]))

START_TEST(every_status_has_its_own_name) {
    int i, j;
    for (i = 0; i < N_STATUSES; ++i) {
        const char *name = otf_strerror(all_statuses[i]);
        ck_assert_ptr_nonnull(name);
        ck_assert_int_gt((int)strlen(name), 0);
        for (j = 0; j < i; ++j) ck_assert_str_ne(name, otf_strerror(all_statuses[j]));
        ck_assert_str_ne(name, otf_strerror(-1000));
    }
    ck_assert_ptr_nonnull(strstr(otf_strerror(-1000), "unknown"));
    ck_assert_ptr_nonnull(strstr(otf_strerror(42), "unknown"));
}
END_TEST

/* The status values are pinned forever; this test is the pin. */
START_TEST(status_values_are_pinned) {
    ck_assert_int_eq(OTF_OK, 0);
    ck_assert_int_eq(OTF_E_NULL, -1);
    ck_assert_int_eq(OTF_E_INVALID_ARG, -2);
    ck_assert_int_eq(OTF_E_DOMAIN, -3);
    ck_assert_int_eq(OTF_E_STRUCT_SIZE, -4);
    ck_assert_int_eq(OTF_E_CAPACITY, -5);
    ck_assert_int_eq(OTF_E_NO_MEMORY, -6);
    ck_assert_int_eq(OTF_E_INTERNAL, -7);
    ck_assert_int_eq(OTF_E_TIMEOUT, -8);
    ck_assert_int_eq(OTF_E_PROTOCOL, -9);
    ck_assert_int_eq(OTF_E_DEVICE, -10);
    ck_assert_int_eq(OTF_E_DISCONNECTED, -11);
    ck_assert_int_eq(OTF_E_STALLED, -12);
    ck_assert_int_eq(OTF_E_FAULTED, -13);
    ck_assert_int_eq(OTF_E_IO, -14);
    ck_assert_int_eq(OTF_E_END_OF_STREAM, -15);
}
END_TEST

START_TEST(runtime_version_matches_header) {
    int32_t major = -1, minor = -1, patch = -1;
    char expected[64];
    otf_version(&major, &minor, &patch);
    ck_assert_int_eq(major, OTF_VERSION_MAJOR);
    ck_assert_int_eq(minor, OTF_VERSION_MINOR);
    ck_assert_int_eq(patch, OTF_VERSION_PATCH);
    snprintf(expected, sizeof expected, "%d.%d.%d", (int)major, (int)minor, (int)patch);
    ck_assert_str_eq(otf_version_string(), expected);
    ck_assert_str_eq(otf_version_string(), OTF_VERSION_STRING);
    otf_version(NULL, NULL, NULL);
}
END_TEST

/* Like errno, a message stays until the next failing call; success leaves it alone. */
START_TEST(success_keeps_the_last_message) {
    double eta;
    OTF_ASSERT_FAILS(otf_physics_water_viscosity(&eta, -5.0), OTF_E_DOMAIN, "temperature_c");
    OTF_ASSERT_OK(otf_physics_water_viscosity(&eta, 20.0));
    ck_assert_ptr_nonnull(strstr(otf_last_error(), "temperature_c"));
}
END_TEST

START_TEST(message_copy_is_snprintf_style) {
    double eta;
    char small[8];
    int length;
    otf_physics_water_viscosity(&eta, NAN);
    length = otf_last_error_copy(NULL, 0);
    ck_assert_int_eq(length, (int)strlen(otf_last_error()));
    ck_assert_int_eq(otf_last_error_copy(small, sizeof small), length);
    ck_assert_int_eq((int)strlen(small), 7);
    ck_assert_int_eq(strncmp(small, otf_last_error(), 7), 0);
}
END_TEST

/* The message names the entry point, so a log line says where it came from. */
START_TEST(message_names_the_function) {
    double f;
    otf_physics_wall_factor(&f, OTF_WALL_PARALLEL, 2.0, 1.0);
    ck_assert_int_eq(strncmp(otf_last_error(), "otf_physics_wall_factor: ", 25), 0);
}
END_TEST

typedef struct thread_report {
    char before[256];
    char after[256];
    otf_frames *shared;
    char handle_message[256];
} thread_report;

static void *fail_on_another_thread(void *arg) {
    thread_report *report = (thread_report *)arg;
    double scale_value;
    snprintf(report->before, sizeof report->before, "%s", otf_last_error());
    otf_physics_stokes_drag(&scale_value, -1.0, 1e-3);
    snprintf(report->after, sizeof report->after, "%s", otf_last_error());
    otf_frames_last_error_copy(report->handle_message, sizeof report->handle_message,
                               report->shared);
    return NULL;
}

/* A thread starts with no message and its failures stay its own; a handle's message is
 * readable from any thread (LabVIEW may switch threads between two calls). */
START_TEST(messages_stay_with_thread_and_handle) {
    pthread_t thread;
    thread_report report;
    double out[3];
    const double in[3] = {1, 2, 3};
    memset(&report, 0, sizeof report);
    OTF_ASSERT_OK(otf_frames_new(&report.shared, NULL));
    OTF_ASSERT_FAILS(otf_frames_convert(out, 1, report.shared, 9, 0, in, 1), OTF_E_INVALID_ARG,
                     "from_frame");
    ck_assert_int_eq(pthread_create(&thread, NULL, fail_on_another_thread, &report), 0);
    ck_assert_int_eq(pthread_join(thread, NULL), 0);
    ck_assert_str_eq(report.before, "");
    ck_assert_ptr_nonnull(strstr(report.after, "radius_um"));
    ck_assert_ptr_nonnull(strstr(report.handle_message, "from_frame"));
    ck_assert_ptr_nonnull(strstr(otf_last_error(), "from_frame"));
    otf_frames_free(report.shared);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("conventions");
    TCase *tc = tcase_create("common");
    tcase_add_test(tc, every_status_has_its_own_name);
    tcase_add_test(tc, status_values_are_pinned);
    tcase_add_test(tc, runtime_version_matches_header);
    tcase_add_test(tc, success_keeps_the_last_message);
    tcase_add_test(tc, message_copy_is_snprintf_style);
    tcase_add_test(tc, message_names_the_function);
    tcase_add_test(tc, messages_stay_with_thread_and_handle);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
