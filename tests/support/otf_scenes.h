/* Scenes the guidance tests share: the paper's rig numbers and small builders. */
#ifndef OTF_SCENES_H
#define OTF_SCENES_H

#include "otf_test.h"

/* The paper's spheres: anchors of 3.69 um diameter, mobile spheres of 3.5 um. */
#define OTF_TEST_R_ANCHOR 1.845
#define OTF_TEST_R_TRAPPED 1.75
#define OTF_TEST_TRAPPED_ID 1

/* A scene with only the trapped sphere (id 1, at the origin) committed. */
static inline otf_scene *otf_test_scene_with_trapped(double radius_um) {
    otf_scene *scene = NULL;
    const double origin[3] = {0, 0, 0};
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, OTF_TEST_TRAPPED_ID, OTF_ROLE_MOBILE, origin, radius_um));
    OTF_ASSERT_OK(otf_scene_set_trapped(scene, OTF_TEST_TRAPPED_ID));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    return scene;
}

/* The trial scene of the metrics tests: anchor 2 at (0, 0, 2), obstacle 3 at (-20, 0, 2),
 * trapped sphere 1 at (-30, 10, 2), all r = 2; pattern angle 0, so the goal is (4, 0, 2). */
static inline otf_scene *otf_test_metrics_scene(void) {
    otf_scene *scene = NULL;
    const double trapped[3] = {-30, 10, 2}, anchor[3] = {0, 0, 2}, obstacle[3] = {-20, 0, 2};
    const double angle = 0;
    OTF_ASSERT_OK(otf_scene_new(&scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 1, OTF_ROLE_MOBILE, trapped, 2.0));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 2, OTF_ROLE_ANCHOR, anchor, 2.0));
    OTF_ASSERT_OK(otf_scene_add_sphere(scene, 3, OTF_ROLE_OBSTACLE, obstacle, 2.0));
    OTF_ASSERT_OK(otf_scene_set_trapped(scene, 1));
    OTF_ASSERT_OK(otf_scene_set_pattern(scene, 2, &angle, 1));
    OTF_ASSERT_OK(otf_scene_select_site(scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(scene));
    return scene;
}

static inline otf_guidance *otf_test_guidance(const otf_scene *scene, const otf_guidance_options *opts) {
    otf_frames *frames = NULL;
    otf_guidance *guidance = NULL;
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_OK(otf_guidance_new(&guidance, scene, frames, opts));
    otf_frames_free(frames); /* the guidance keeps its scale */
    return guidance;
}

static inline void otf_test_forces_init(otf_guidance_forces *f) {
    memset(f, 0, sizeof *f);
    f->struct_size = sizeof *f;
}

static inline double otf_test_norm(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

#endif /* OTF_SCENES_H */
