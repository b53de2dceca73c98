/* tip.c -- the bend scene through the library: the free end at t = 3 s.
 *   cc tip.c $(pkg-config --cflags --libs lcebeam) -o tip && ./tip [J]      */
#include <lcebeam.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    char err[1024];
    lcebeam_scene *sc = NULL;
    lcebeam_run *run = NULL;
    if (lcebeam_scene_load_builtin("bend", &sc, err, sizeof err) != LCEBEAM_OK ||
        (argc > 1 && lcebeam_scene_set(sc, "J", argv[1]) != LCEBEAM_OK && snprintf(err, sizeof err, "%s", lcebeam_scene_errmsg(sc))) ||
        lcebeam_run_new(sc, &run, err, sizeof err) != LCEBEAM_OK) {
        fprintf(stderr, "tip: %s\n", err);
        lcebeam_scene_free(sc);
        return 2;
    }
    if (lcebeam_run_advance(run, 3.0) != LCEBEAM_OK) {   /* 3 s is an output time: reached exactly */
        fprintf(stderr, "tip: %s\n", lcebeam_run_errmsg(run));
        return 3;
    }
    long n;
    const double *t = lcebeam_run_column(run, "t", &n), *x = lcebeam_run_column(run, "tip_x", &n),
                 *y = lcebeam_run_column(run, "tip_y", &n);
    printf("lcebeam %s: bend, t = %.17g s: tip_x = %.17g m, tip_y = %.17g m\n", lcebeam_version(), t[n - 1],
           x[n - 1], y[n - 1]);
    lcebeam_run_free(run);
    lcebeam_scene_free(sc);
    return 0;
}
