/*
 * coco_read.h - the annotations of one image of a COCO instances file
 * (a background's labels="coco"; docs/compositing.md#labels-of-a-composite),
 * read with Jansson.
 *
 * Masks: an object's segmentation becomes a W x H mask (row-major, 1
 * inside).  Polygons: a pixel (x, y) is inside when its centre
 * (x + 0.5, y + 0.5), in COCO's coordinates (pixel edges at integers, as
 * its bboxes), lies inside the polygon by the even-odd rule; the object's
 * polygons are united (as pycocotools' annToRLE merges them).  RLE: the
 * uncompressed counts or the compressed counts string (pycocotools'
 * encoding), column-major, starting with a run of zeros.
 *
 * Ownership: the caller frees the objects with sp__coco_objects_free.
 */
#ifndef SP_IO_COCO_READ_H
#define SP_IO_COCO_READ_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/status.h"

/* Files larger than this are refused (the whole file is parsed in memory). */
#define SP__COCO_MAX_BYTES (256u * 1024u * 1024u)
/* At most this many annotations of the one image are taken; more is an error. */
#define SP__COCO_MAX_OBJECTS 32767u
/* The masks of the image's objects (one byte per pixel each) may take at
 * most this many bytes together. */
#define SP__COCO_MAX_MASK_BYTES (UINT64_C(1) << 30)

typedef struct sp__coco_object {
    uint64_t id;            /* the annotation's id in the file */
    char *category;         /* its category's name (owned) */
    double bbox[4];         /* x, y, w, h as in the file */
    double area;            /* as in the file */
    int iscrowd;
    uint8_t *mask;          /* width * height, row-major, 1 inside; NULL: no segmentation */
    uint64_t mask_pixels;   /* pixels of mask */
    /* filled by the composite (composite.c): what stays visible of the mask
     * where no inserted object is visible */
    uint64_t visible, hidden;
    uint32_t vx0, vy0, vx1, vy1;   /* the visible pixels' box, inclusive (visible > 0) */
    double occlusion;              /* hidden / mask_pixels */
    int kitti_occluded;            /* 0, 1, 2 from occlusion; 3 without a mask */
    /* the database class of the category (composite.c); 0: none */
    int has_class;
    uint32_t class_id;
    const char *class_name;        /* the database's */
} sp__coco_object;

/* A bbox or polygon point may reach this many pixels beyond the image's
 * edges (boxes computed from polygons overshoot by fractions of a pixel);
 * further out, the annotation is refused (labels of an image of another
 * size). */
#define SP__COCO_EDGE_TOLERANCE 1.0

/* Read the annotations of the image whose file_name is file_name from the
 * COCO file path.  The image's width and height must be width x height.
 * Refused (SP_ERROR_INVALID_INPUT with *error, owned, "what is wrong" and
 * *line its line in the file): a file that cannot be read or is larger
 * than SP__COCO_MAX_BYTES (line 0), invalid JSON (Jansson's line), no
 * "images" / "annotations" / "categories" arrays (the root's line), no image
 * or two images of that file_name (the "images" key's line; the second
 * image's), an image without integer id, width, height or of another size
 * (the image's line), and for each annotation of the image (its line): no
 * integer image_id or category_id, a category_id that is not one of the
 * file's categories, a bbox that is not 4 finite numbers (w, h >= 0) or
 * reaches more than SP__COCO_EDGE_TOLERANCE outside the image, a bad area
 * or iscrowd, a polygon of fewer than 3 points or with a point outside the
 * image (same tolerance), an RLE whose size is not [height, width] or whose
 * counts do not cover the image exactly.  The composite
 * (render/composite.c) and `synthpipe check` (sp_database_check_backgrounds)
 * read with it. */
sp_status sp__coco_read_image(const char *path, const char *file_name, uint32_t width,
                              uint32_t height, sp__coco_object **objects, size_t *count,
                              char **error, int *line);
void sp__coco_objects_free(sp__coco_object *objects, size_t count);

/* The same in two steps, to read several images of one file parsing it
 * once (`synthpipe check`): open (the file-level refusals above), then the
 * image (the others); close frees it. */
typedef struct sp__coco_file sp__coco_file;
sp_status sp__coco_file_open(const char *path, sp__coco_file **out, char **error, int *line);
sp_status sp__coco_file_image(const sp__coco_file *file, const char *file_name, uint32_t width,
                              uint32_t height, sp__coco_object **objects, size_t *count,
                              char **error, int *line);
void sp__coco_file_close(sp__coco_file *file);

#endif
