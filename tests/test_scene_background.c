/*
 * test_scene_background.c - the scene reader of <background> (issue 12,
 * docs/compositing.md#the-composite): every attribute through
 * sp_scene_desc_background(), the defaults of the optional ones, and the
 * reader's refusals as file:line.
 */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "synthpipe/scene.h"

static char *scene(const char *background)
{
    return sp__asprintf(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<scene format=\"1\" scenario=\"comp\" database=\"t\" index=\"0\">\n"
        "  <sample sequence=\"sobol-owen\" seed=\"3\" point=\"0\" dimensions=\"1\">0.5</sample>\n"
        "  <parameters>\n"
        "    <param name=\"camera.azimuth\" coord=\"0\" u=\"0.5\" value=\"200\"/>\n"
        "  </parameters>\n"
        "  <image width=\"1242\" height=\"375\" spp=\"4\" max_bounces=\"4\"/>\n"
        "  <camera projection=\"intrinsics\" fx=\"721.5377\" fy=\"721.5377\" cx=\"610.0593\" "
        "cy=\"173.354\" skew=\"0\">\n"
        "    <position>0 0 1.65</position>\n    <target>0 10 1.65</target>\n"
        "    <up>0 0 1</up>\n"
        "    <matrix>1 0 0 0 0 0 1 0 0 -1 0 1.65 0 0 0 1</matrix>\n"
        "  </camera>\n"
        "  <ground mode=\"catcher\" size=\"40\"/>\n"
        "%s"
        "</scene>\n",
        background);
}

static void test_all_attributes(void **state)
{
    (void)state;
    char *s = scene("  <background id=\"kitti_000010\" image=\"backgrounds/kitti_000010.png\" "
                    "width=\"1242\" height=\"375\" depth=\"backgrounds/d.exr\" depth_scale=\"0.001\" "
                    "occupancy=\"backgrounds/o.png\" distortion=\"-0.3 0.1 0.001 -0.002 0.01\" "
                    "labels=\"kitti\" labels_file=\"backgrounds/000010.txt\" "
                    "colour_match=\"statistics\"/>\n");
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    sp_scene_desc *d;
    assert_int_equal(sp_scene_desc_read_memory(s, strlen(s), "s.xml", diag, &d), SP_OK);
    const sp_scene_background_info *b = sp_scene_desc_background(d);
    assert_non_null(b);
    assert_string_equal(b->id, "kitti_000010");
    assert_string_equal(b->image, "backgrounds/kitti_000010.png");
    assert_int_equal(b->width, 1242);
    assert_int_equal(b->height, 375);
    assert_string_equal(b->depth, "backgrounds/d.exr");
    assert_true(b->depth_scale == 0.001);
    assert_string_equal(b->occupancy, "backgrounds/o.png");
    assert_int_equal(b->has_distortion, 1);
    const double k[5] = {-0.3, 0.1, 0.001, -0.002, 0.01};
    for (int i = 0; i < 5; i++)
        assert_true(b->distortion[i] == k[i]);
    assert_int_equal(b->labels, SP_BACKGROUND_LABELS_KITTI);
    assert_string_equal(b->labels_file, "backgrounds/000010.txt");
    assert_null(b->labels_image);
    assert_int_equal(b->colour_match, SP_COLOUR_MATCH_STATISTICS);
    sp_scene_desc_free(d);
    free(s);
    /* the optional attributes absent: their defaults */
    s = scene("  <background id=\"p\" image=\"backgrounds/p.jpg\" width=\"1242\" height=\"375\" "
              "labels=\"coco\" labels_file=\"backgrounds/coco.json\" labels_image=\"p.jpg\"/>\n");
    assert_int_equal(sp_scene_desc_read_memory(s, strlen(s), "s.xml", diag, &d), SP_OK);
    b = sp_scene_desc_background(d);
    assert_null(b->depth);
    assert_true(b->depth_scale == 1);
    assert_null(b->occupancy);
    assert_int_equal(b->has_distortion, 0);
    assert_int_equal(b->labels, SP_BACKGROUND_LABELS_COCO);
    assert_string_equal(b->labels_image, "p.jpg");
    assert_int_equal(b->colour_match, SP_COLOUR_MATCH_NONE);
    sp_scene_desc_free(d);
    free(s);
    /* no <background>: NULL */
    s = scene("");
    assert_int_equal(sp_scene_desc_read_memory(s, strlen(s), "s.xml", diag, &d), SP_OK);
    assert_null(sp_scene_desc_background(d));
    sp_scene_desc_free(d);
    free(s);
    sp_diagnostics_free(diag);
}

static void test_refused(void **state)
{
    (void)state;
    static const struct {
        const char *element, *message;
    } cases[] = {
        {"  <background id=\"p\" image=\"b/p.png\" width=\"1240\" height=\"375\"/>\n",
         "s.xml:15: <background width height>: the photo is 1240x375 pixels but the <image> is "
         "1242x375"},
        {"  <background id=\"p\" image=\"b/p.png\" width=\"1242\" height=\"375\" "
         "depth=\"b/d.exr\" depth_scale=\"0\"/>\n",
         "s.xml:15: <background depth_scale>: metres per unit must be a positive number"},
        {"  <background id=\"p\" image=\"b/p.png\" width=\"1242\" height=\"375\" labels=\"coco\" "
         "labels_file=\"b/c.json\"/>\n",
         "s.xml:15: <background labels=\"coco\">: labels_image names the photo"},
        /* the schema: a distortion of four numbers */
        {"  <background id=\"p\" image=\"b/p.png\" width=\"1242\" height=\"375\" "
         "distortion=\"1 2 3 4\"/>\n",
         "s.xml:15:"},
    };
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *s = scene(cases[i].element);
        sp_diagnostics_clear(diag);
        sp_scene_desc *d = (sp_scene_desc *)1;
        assert_int_equal(sp_scene_desc_read_memory(s, strlen(s), "s.xml", diag, &d),
                         SP_ERROR_INVALID_INPUT);
        assert_null(d);
        char *text = NULL;
        size_t len = 0;
        FILE *mf = open_memstream(&text, &len);
        sp_diagnostics_print(diag, mf);
        fclose(mf);
        if (!strstr(text, cases[i].message))
            fail_msg("case %zu: expected '%s' in:\n%s", i, cases[i].message, text);
        free(text);
        free(s);
    }
    sp_diagnostics_free(diag);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_all_attributes),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
