/*
 * Host yardstick for the pose bench: Waters' geoface muscle model the way the
 * original C computes it, written for this project from the description in
 * ../shared/reference/waters/FORMAT.md (no line of the original sources is
 * used; they are not in ../shared). Like the C it keeps no shared vertices:
 * 882 polygons x 3 corner records, every muscle visits all 2646 records, and
 * smooth normals are plain means over the polygons at each corner.
 *
 *   waters_loop check DATA_DIR      prints every corner's x y z after the 18
 *                                   muscles at 1.0 (compared bit for bit with
 *                                   golden/muscles.json by pose_yardstick.sh)
 *   waters_loop time DATA_DIR N     median of N individually timed calls of
 *                                   "reset + 18 muscles at 1.0" and of the
 *                                   normal update, in microseconds
 *
 * It is a measuring stick, not part of Mimic: nothing links against it.
 * Build: gcc -O2 -std=c99 -ffp-contract=off waters_loop.c -lm
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_NODES 512
#define MAX_POLYS 1024
#define MAX_MUSCLES 32
#define MAX_PLIST 32

typedef struct {
    float xyz[3], nxyz[3], norm[3];
    int np;
    int plist[MAX_PLIST];
} Corner;

typedef struct {
    float head[3], tail[3], fs, fe, zone;
} Muscle;

static float nodes[MAX_NODES][3];
static Corner corners[MAX_POLYS][3];
static float flat[MAX_POLYS][3];
static int npolys;
static Muscle muscles[MAX_MUSCLES];
static int nmuscles;

static FILE *open_in(const char *dir, const char *name) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        exit(2);
    }
    return f;
}

static void add_triangle(int a, int b, int c) {
    int ids[3] = {a - 1, b - 1, c - 1};
    if (npolys + 2 > MAX_POLYS) {
        fprintf(stderr, "too many polygons\n");
        exit(2);
    }
    /* The triangle, then right after it its mirror (x negated) with the
       first two corners swapped. */
    for (int j = 0; j < 3; j++)
        memcpy(corners[npolys][j].xyz, nodes[ids[j]], sizeof(float[3]));
    int mirror_order[3] = {1, 0, 2};
    for (int j = 0; j < 3; j++) {
        float *p = nodes[ids[mirror_order[j]]];
        corners[npolys + 1][j].xyz[0] = -p[0];
        corners[npolys + 1][j].xyz[1] = p[1];
        corners[npolys + 1][j].xyz[2] = p[2];
    }
    npolys += 2;
}

static void load(const char *dir) {
    FILE *f = open_in(dir, "faceline.dat");
    int n;
    if (fscanf(f, "%d", &n) != 1 || n > MAX_NODES) exit(2);
    for (int i = 0; i < n; i++)
        if (fscanf(f, "%f %f %f", &nodes[i][0], &nodes[i][1], &nodes[i][2]) != 3) exit(2);
    fclose(f);

    f = open_in(dir, "index.dat");
    int rows;
    if (fscanf(f, "%d", &rows) != 1) exit(2);
    for (int r = 0; r < rows; r++) {
        int a, b, c, d;
        if (fscanf(f, "%d %d %d %d", &a, &b, &c, &d) != 4) exit(2);
        if (a == 1000) {
            add_triangle(b, c, d);
        } else {
            add_triangle(a, b, c);
            add_triangle(a, c, d);
        }
    }
    fclose(f);
    for (int i = 0; i < npolys; i++)
        for (int j = 0; j < 3; j++)
            memcpy(corners[i][j].nxyz, corners[i][j].xyz, sizeof(float[3]));

    f = open_in(dir, "muscle.dat");
    if (fscanf(f, "%d", &nmuscles) != 1 || nmuscles > MAX_MUSCLES) exit(2);
    for (int m = 0; m < nmuscles; m++) {
        char name[256];
        float clampv;
        Muscle *M = &muscles[m];
        if (fscanf(f, "%255s %f %f %f %f %f %f %f %f %f %f", name, &M->head[0], &M->head[1],
                   &M->head[2], &M->tail[0], &M->tail[1], &M->tail[2], &M->fs, &M->fe,
                   &M->zone, &clampv) != 11)
            exit(2);
    }
    fclose(f);

    /* Polygons at each corner: every polygon with a corner at exactly the
       same position (0.0 == -0.0), in polygon order. */
    for (int i = 0; i < npolys; i++)
        for (int j = 0; j < 3; j++) {
            Corner *c = &corners[i][j];
            c->np = 0;
            for (int k = 0; k < npolys; k++)
                for (int l = 0; l < 3; l++) {
                    float *q = corners[k][l].xyz;
                    if (q[0] == c->xyz[0] && q[1] == c->xyz[1] && q[2] == c->xyz[2]) {
                        if (c->np == MAX_PLIST) exit(2);
                        c->plist[c->np++] = k;
                        break;
                    }
                }
        }
}

static void reset(void) {
    for (int i = 0; i < npolys; i++)
        for (int j = 0; j < 3; j++)
            memcpy(corners[i][j].xyz, corners[i][j].nxyz, sizeof(float[3]));
}

static float length(float x, float y, float z) {
    return (float)sqrt((double)(x * x + y * y + z * z));
}

/* FORMAT.md "activate_muscle: the exact maths", H = file head, T = file tail. */
static void activate(const Muscle *M, float v) {
    const float *H = M->head, *T = M->tail;
    float radf = (float)(180.0 / 3.14159265358979323846);
    float zone_rad = M->zone / radf;
    float cos_zone = (float)cos((double)zone_rad);
    float a[3] = {H[0] - T[0], H[1] - T[1], H[2] - T[2]};
    float len = length(a[0], a[1], a[2]);
    for (int i = 0; i < npolys; i++)
        for (int j = 0; j < 3; j++) {
            float *p = corners[i][j].xyz;
            float b[3] = {p[0] - T[0], p[1] - T[1], p[2] - T[2]};
            float d = length(b[0], b[1], b[2]);
            if (!(len > 0.0f && d > 0.0f)) continue;
            float cos_a = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (len * d);
            if (cos_a < cos_zone || d > M->fe) continue;
            float k = (float)((double)v * (1.0 - (double)(float)(cos_a / cos_zone)));
            if (d >= M->fs) {
                float t = (d - M->fs) / (M->fe - M->fs);
                float r = (float)cos((double)t * 90.0 * 0.017453292);
                for (int c = 0; c < 3; c++) p[c] += (b[c] * k) * r;
            } else {
                for (int c = 0; c < 3; c++) p[c] += b[c] * k;
            }
        }
}

/* FORMAT.md "Normals": flat normals per polygon, then the plain mean at each corner. */
static void normals(void) {
    for (int i = 0; i < npolys; i++) {
        float *p1 = corners[i][0].xyz, *p2 = corners[i][1].xyz, *p3 = corners[i][2].xyz;
        float coa = -(p1[1] * (p2[2] - p3[2]) + p2[1] * (p3[2] - p1[2]) + p3[1] * (p1[2] - p2[2]));
        float cob = -(p1[2] * (p2[0] - p3[0]) + p2[2] * (p3[0] - p1[0]) + p3[2] * (p1[0] - p2[0]));
        float coc = -(p1[0] * (p2[1] - p3[1]) + p2[0] * (p3[1] - p1[1]) + p3[0] * (p1[1] - p2[1]));
        float l = length(coa, cob, coc);
        flat[i][0] = coa / l;
        flat[i][1] = cob / l;
        flat[i][2] = coc / l;
    }
    for (int i = 0; i < npolys; i++)
        for (int j = 0; j < 3; j++) {
            Corner *c = &corners[i][j];
            float s[3] = {0, 0, 0};
            for (int k = 0; k < c->np; k++)
                for (int e = 0; e < 3; e++) s[e] += flat[c->plist[k]][e];
            for (int e = 0; e < 3; e++) c->norm[e] = s[e] / (float)c->np;
        }
}

static void pose(void) {
    reset();
    for (int m = 0; m < nmuscles; m++) activate(&muscles[m], 1.0f);
}

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int cmp(const void *x, const void *y) {
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

static double median_us(void (*f)(void), int n) {
    double *s = malloc(sizeof(double) * (size_t)n);
    for (int i = 0; i < 200 && i < n; i++) f();
    for (int i = 0; i < n; i++) {
        double t = now_ns();
        f();
        s[i] = now_ns() - t;
    }
    qsort(s, (size_t)n, sizeof(double), cmp);
    double m = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    free(s);
    return m / 1e3;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s check DATA_DIR | time DATA_DIR ITERATIONS\n", argv[0]);
        return 2;
    }
    load(argv[2]);
    if (strcmp(argv[1], "check") == 0) {
        pose();
        normals();
        for (int i = 0; i < npolys; i++)
            for (int j = 0; j < 3; j++)
                printf("%.9g %.9g %.9g\n", corners[i][j].xyz[0], corners[i][j].xyz[1],
                       corners[i][j].xyz[2]);
        return 0;
    }
    if (strcmp(argv[1], "time") == 0 && argc >= 4) {
        int n = atoi(argv[3]);
        if (n < 1) return 2;
        double muscles_us = median_us(pose, n);
        double normals_us = median_us(normals, n);
        printf("polygons %d corners %d muscles %d\n", npolys, 3 * npolys, nmuscles);
        printf("muscles %.2f us\nnormals %.2f us\ntotal %.2f us\n", muscles_us, normals_us,
               muscles_us + normals_us);
        return 0;
    }
    fprintf(stderr, "unknown mode %s\n", argv[1]);
    return 2;
}
