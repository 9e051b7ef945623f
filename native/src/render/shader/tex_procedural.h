/*
 * tex_procedural.h - the procedural texture nodes of Blender 3.4 / Cycles as
 * pure C functions: Noise, Voronoi, Musgrave, Wave, Magic, Brick, Checker,
 * Gradient and White Noise.  Each gives what Cycles' SVM kernel gives at the
 * same point (within 1e-4; the agreement measured against Blender itself is
 * in docs/shader-nodes.md and tested by tests/blender/node_oracle.py).
 * Internal (sp__ prefix).
 *
 * Conventions (for the shader compiler, render/shader/compile.c):
 *
 *   - One function per node, sp__svm_tex_<node>.  Its arguments are the
 *     node's props (enums below, ints, floats) and its input sockets in
 *     Blender's order, by value: a Vector socket is `const float co[3]`, a
 *     Color socket `const float c[3]` (RGB; Cycles drops the alpha of colour
 *     inputs), a float socket `float`.  The values are the sockets' values
 *     as the VM has them: linked or the node's unlinked default.  When a
 *     texture's Vector input is unlinked Cycles uses the Generated texture
 *     coordinate (Checker, Brick, Magic, Noise, Wave, Voronoi, Musgrave,
 *     Gradient) or, for White Noise, the position: the compiler binds that,
 *     not these functions.
 *   - Outputs are pointers, each may be NULL: the function then skips the
 *     work that only that output needs (e.g. the Noise Color's two extra
 *     fractal noises, the Voronoi Color hash).  Color outputs are float[3]
 *     RGB (the Color socket's alpha is 1 in Blender).
 *   - Scale is applied inside, as Cycles does (co * scale, w * scale).
 *   - Clamps are Cycles': Noise/Wave detail to [0, 15] and roughness to
 *     [0, 1] inside the fractal noise; Voronoi randomness to [0, 1],
 *     smoothness / 2 to [0, 0.5]; Musgrave detail to [0, 15], dimension and
 *     lacunarity to >= 1e-5; Magic depth is used as given (0..10 matter).
 *   - Float math as in Cycles (single precision); no global state, no
 *     tables built at run time: every function is pure and thread-safe.
 *     Non-finite inputs give a finite value where Cycles guarantees one
 *     (the noise functions pass through ensure_finite), otherwise whatever
 *     the float arithmetic gives.
 *
 * Enum props: each has an enum with explicit values and a parser
 *   int sp__svm_<node>_<prop>_parse(const char *blender_identifier, int *out)
 * that stores the enum value for Blender's RNA enum identifier and returns 0,
 * or returns -1 (and leaves *out alone) for an unknown identifier or NULL.
 */
#ifndef SP_SHADER_TEX_PROCEDURAL_H
#define SP_SHADER_TEX_PROCEDURAL_H

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * Enums and their parsers
 * ====================================================================== */

/* Texture dimensions: props noise_dimensions (TexNoise, TexWhiteNoise),
 * voronoi_dimensions (TexVoronoi), musgrave_dimensions (TexMusgrave).
 * Identifiers "1D", "2D", "3D", "4D".  1D uses W only, 2D co[0..1], 3D co,
 * 4D co and W. */
typedef enum sp__svm_dimensions {
    SP__SVM_DIM_1D = 1,
    SP__SVM_DIM_2D = 2,
    SP__SVM_DIM_3D = 3,
    SP__SVM_DIM_4D = 4
} sp__svm_dimensions;

/* TexNoise prop noise_dimensions. */
int sp__svm_noise_dimensions_parse(const char *blender_identifier, int *out);
/* TexWhiteNoise prop noise_dimensions. */
int sp__svm_white_noise_dimensions_parse(const char *blender_identifier, int *out);
/* TexVoronoi prop voronoi_dimensions. */
int sp__svm_voronoi_dimensions_parse(const char *blender_identifier, int *out);
/* TexMusgrave prop musgrave_dimensions. */
int sp__svm_musgrave_dimensions_parse(const char *blender_identifier, int *out);

/* TexVoronoi prop feature. */
typedef enum sp__svm_voronoi_feature {
    SP__SVM_VORONOI_F1 = 0,               /* "F1" */
    SP__SVM_VORONOI_F2 = 1,               /* "F2" */
    SP__SVM_VORONOI_SMOOTH_F1 = 2,        /* "SMOOTH_F1" */
    SP__SVM_VORONOI_DISTANCE_TO_EDGE = 3, /* "DISTANCE_TO_EDGE" */
    SP__SVM_VORONOI_N_SPHERE_RADIUS = 4   /* "N_SPHERE_RADIUS" */
} sp__svm_voronoi_feature;
int sp__svm_voronoi_feature_parse(const char *blender_identifier, int *out);

/* TexVoronoi prop distance (the metric; 1D always uses |a - b|). */
typedef enum sp__svm_voronoi_distance {
    SP__SVM_VORONOI_EUCLIDEAN = 0, /* "EUCLIDEAN" */
    SP__SVM_VORONOI_MANHATTAN = 1, /* "MANHATTAN" */
    SP__SVM_VORONOI_CHEBYCHEV = 2, /* "CHEBYCHEV" */
    SP__SVM_VORONOI_MINKOWSKI = 3  /* "MINKOWSKI" (input Exponent) */
} sp__svm_voronoi_distance;
int sp__svm_voronoi_distance_parse(const char *blender_identifier, int *out);

/* TexMusgrave prop musgrave_type. */
typedef enum sp__svm_musgrave_type {
    SP__SVM_MUSGRAVE_MULTIFRACTAL = 0,        /* "MULTIFRACTAL" */
    SP__SVM_MUSGRAVE_FBM = 1,                 /* "FBM" */
    SP__SVM_MUSGRAVE_HYBRID_MULTIFRACTAL = 2, /* "HYBRID_MULTIFRACTAL" */
    SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL = 3, /* "RIDGED_MULTIFRACTAL" */
    SP__SVM_MUSGRAVE_HETERO_TERRAIN = 4       /* "HETERO_TERRAIN" */
} sp__svm_musgrave_type;
int sp__svm_musgrave_type_parse(const char *blender_identifier, int *out);

/* TexWave prop wave_type. */
typedef enum sp__svm_wave_type {
    SP__SVM_WAVE_BANDS = 0, /* "BANDS" */
    SP__SVM_WAVE_RINGS = 1  /* "RINGS" */
} sp__svm_wave_type;
int sp__svm_wave_type_parse(const char *blender_identifier, int *out);

/* TexWave prop bands_direction (used when wave_type is BANDS). */
typedef enum sp__svm_wave_bands_direction {
    SP__SVM_WAVE_BANDS_X = 0,       /* "X" */
    SP__SVM_WAVE_BANDS_Y = 1,       /* "Y" */
    SP__SVM_WAVE_BANDS_Z = 2,       /* "Z" */
    SP__SVM_WAVE_BANDS_DIAGONAL = 3 /* "DIAGONAL" */
} sp__svm_wave_bands_direction;
int sp__svm_wave_bands_direction_parse(const char *blender_identifier, int *out);

/* TexWave prop rings_direction (used when wave_type is RINGS). */
typedef enum sp__svm_wave_rings_direction {
    SP__SVM_WAVE_RINGS_X = 0,        /* "X" */
    SP__SVM_WAVE_RINGS_Y = 1,        /* "Y" */
    SP__SVM_WAVE_RINGS_Z = 2,        /* "Z" */
    SP__SVM_WAVE_RINGS_SPHERICAL = 3 /* "SPHERICAL" */
} sp__svm_wave_rings_direction;
int sp__svm_wave_rings_direction_parse(const char *blender_identifier, int *out);

/* TexWave prop wave_profile. */
typedef enum sp__svm_wave_profile {
    SP__SVM_WAVE_SIN = 0, /* "SIN" */
    SP__SVM_WAVE_SAW = 1, /* "SAW" */
    SP__SVM_WAVE_TRI = 2  /* "TRI" */
} sp__svm_wave_profile;
int sp__svm_wave_profile_parse(const char *blender_identifier, int *out);

/* TexGradient prop gradient_type. */
typedef enum sp__svm_gradient_type {
    SP__SVM_GRADIENT_LINEAR = 0,           /* "LINEAR" */
    SP__SVM_GRADIENT_QUADRATIC = 1,        /* "QUADRATIC" */
    SP__SVM_GRADIENT_EASING = 2,           /* "EASING" */
    SP__SVM_GRADIENT_DIAGONAL = 3,         /* "DIAGONAL" */
    SP__SVM_GRADIENT_RADIAL = 4,           /* "RADIAL" */
    SP__SVM_GRADIENT_QUADRATIC_SPHERE = 5, /* "QUADRATIC_SPHERE" */
    SP__SVM_GRADIENT_SPHERICAL = 6         /* "SPHERICAL" */
} sp__svm_gradient_type;
int sp__svm_gradient_type_parse(const char *blender_identifier, int *out);

/* ======================================================================
 * Noise building blocks (Cycles svm_noise.h, svm_fractal_noise.h)
 * ====================================================================== */

/* Signed Perlin noise in 1..4D as Blender's "snoise": improved Perlin
 * gradient noise (quintic fade, Blender's gradient sets), lattice points
 * hashed with sp__hash_uint..uint4, scaled by Blender's constants (0.25,
 * 0.6616, 0.9820, 0.8344) and made finite.  Range about [-1, 1]. */
float sp__svm_snoise_1d(float x);
float sp__svm_snoise_2d(float x, float y);
float sp__svm_snoise_3d(const float p[3]);
float sp__svm_snoise_4d(const float p[3], float w);

/* Unsigned noise 0.5 * snoise + 0.5, range about [0, 1]. */
float sp__svm_noise_1d(float x);
float sp__svm_noise_2d(float x, float y);
float sp__svm_noise_3d(const float p[3]);
float sp__svm_noise_4d(const float p[3], float w);

/* Blender's fractal noise (sum of unsigned noise octaves at doubling
 * frequency, amplitude multiplied by roughness per octave, normalised by the
 * sum of amplitudes).  octaves = the Detail input, clamped to [0, 15]; a
 * fractional part blends in one more octave; roughness clamped to [0, 1].
 * Range about [0, 1]. */
float sp__svm_fractal_noise_1d(float x, float octaves, float roughness);
float sp__svm_fractal_noise_2d(float x, float y, float octaves, float roughness);
float sp__svm_fractal_noise_3d(const float p[3], float octaves, float roughness);
float sp__svm_fractal_noise_4d(const float p[3], float w, float octaves, float roughness);

/* ======================================================================
 * Texture nodes
 * ====================================================================== */

/*
 * Noise Texture (ShaderNodeTexNoise, type "TexNoise").
 *   prop noise_dimensions -> dims (sp__svm_dimensions)
 *   inputs Vector co, W w, Scale, Detail, Roughness, Distortion
 *   outputs Fac (float), Color (RGB)
 * Point p = co * scale (and w * scale); with Distortion != 0 each coordinate
 * is displaced by distortion * snoise(p + offset_i) (Blender's per-axis
 * random offsets); Fac = fractal noise at p; Color = (Fac, fractal noise at
 * two more offsets of p).
 */
void sp__svm_tex_noise(int dims, const float co[3], float w, float scale, float detail,
                       float roughness, float distortion, float *fac, float color[3]);

/*
 * Voronoi Texture (ShaderNodeTexVoronoi, type "TexVoronoi").
 *   props voronoi_dimensions -> dims, feature (sp__svm_voronoi_feature),
 *         distance (sp__svm_voronoi_distance)
 *   inputs Vector co, W w, Scale, Smoothness (SMOOTH_F1 only), Exponent
 *          (MINKOWSKI only), Randomness
 *   outputs Distance (float), Color (RGB, the cell's hash), Position (the
 *           feature point, divided by scale, in co's space: for 1D
 *           (0, 0, 0) and only W is set, for 2D z = 0), W (4D and 1D: the
 *           point's w / scale; 2D/3D: 0), Radius (N_SPHERE_RADIUS only)
 * Outputs a feature does not produce are set to 0 (Distance/Color/Position
 * /W for N_SPHERE_RADIUS; Color/Position/W/Radius for DISTANCE_TO_EDGE;
 * Radius for the others), as Cycles leaves them.
 */
void sp__svm_tex_voronoi(int dims, int feature, int metric, const float co[3], float w,
                         float scale, float smoothness, float exponent, float randomness,
                         float *distance, float color[3], float position[3], float *out_w,
                         float *radius);

/*
 * Musgrave Texture (ShaderNodeTexMusgrave, type "TexMusgrave").
 *   props musgrave_dimensions -> dims, musgrave_type (sp__svm_musgrave_type)
 *   inputs Vector co, W w, Scale, Detail, Dimension, Lacunarity, Offset
 *          (RIDGED, HYBRID, HETERO only), Gain (RIDGED, HYBRID only)
 *   output Fac (float, not clamped)
 * Noise is Blender's snoise; Detail is the octave count (clamped to
 * [0, 15], fractional part blended for FBM, MULTIFRACTAL, HYBRID, HETERO;
 * RIDGED uses the integer part only, as Cycles).
 */
float sp__svm_tex_musgrave(int dims, int type, const float co[3], float w, float scale,
                           float detail, float dimension, float lacunarity, float offset,
                           float gain);

/*
 * Wave Texture (ShaderNodeTexWave, type "TexWave").
 *   props wave_type, bands_direction, rings_direction, wave_profile
 *   inputs Vector co, Scale, Distortion, Detail, Detail Scale,
 *          Detail Roughness, Phase Offset
 *   outputs Color (RGB, (Fac, Fac, Fac)), Fac (float)
 */
void sp__svm_tex_wave(int wave_type, int bands_direction, int rings_direction, int profile,
                      const float co[3], float scale, float distortion, float detail,
                      float detail_scale, float detail_roughness, float phase_offset,
                      float color[3], float *fac);

/*
 * Magic Texture (ShaderNodeTexMagic, type "TexMagic").
 *   prop turbulence_depth -> depth (int, Blender allows 0..10)
 *   inputs Vector co, Scale, Distortion
 *   outputs Color (RGB), Fac (float, the mean of the colour's components)
 */
void sp__svm_tex_magic(int depth, const float co[3], float scale, float distortion,
                       float color[3], float *fac);

/*
 * Brick Texture (ShaderNodeTexBrick, type "TexBrick").
 *   props offset (float, Blender 0..1), offset_frequency (int, 1..99),
 *         squash (float, 0..99), squash_frequency (int, 1..99)
 *   inputs Vector co, Color1, Color2, Mortar (RGB each), Scale, Mortar Size,
 *          Mortar Smooth, Bias, Brick Width, Row Height
 *   outputs Color (RGB: the brick's tint between Color1 and Color2, mixed
 *           with Mortar by Fac), Fac (float: 1 in the mortar, 0 on bricks,
 *           smooth in between)
 * As in Cycles the offset and squash apply only when both frequencies are
 * non-zero.
 */
void sp__svm_tex_brick(float offset, int offset_frequency, float squash, int squash_frequency,
                       const float co[3], const float color1[3], const float color2[3],
                       const float mortar[3], float scale, float mortar_size,
                       float mortar_smooth, float bias, float brick_width, float row_height,
                       float color[3], float *fac);

/*
 * Checker Texture (ShaderNodeTexChecker, type "TexChecker").
 *   inputs Vector co, Color1, Color2 (RGB), Scale
 *   outputs Color (RGB: Color1 where Fac is 1, else Color2), Fac (0 or 1)
 */
void sp__svm_tex_checker(const float co[3], const float color1[3], const float color2[3],
                         float scale, float color[3], float *fac);

/*
 * Gradient Texture (ShaderNodeTexGradient, type "TexGradient").
 *   prop gradient_type (sp__svm_gradient_type)
 *   input Vector co
 *   outputs Color (RGB, (Fac, Fac, Fac)), Fac (float, clamped to [0, 1])
 */
void sp__svm_tex_gradient(int type, const float co[3], float color[3], float *fac);

/*
 * White Noise Texture (ShaderNodeTexWhiteNoise, type "TexWhiteNoise").
 *   prop noise_dimensions -> dims
 *   inputs Vector co, W w (no Scale: the bits of the coordinates are
 *          hashed, so every distinct float point gives an independent value)
 *   outputs Value (float in [0, 1]), Color (RGB, each in [0, 1])
 */
void sp__svm_tex_white_noise(int dims, const float co[3], float w, float *value,
                             float color[3]);

#ifdef __cplusplus
}
#endif

#endif /* SP_SHADER_TEX_PROCEDURAL_H */
