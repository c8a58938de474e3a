/* Calls one function of each optional backend's header through the umbrella
 * header and prints NAME=ON when it worked, NAME=OFF when the build reports
 * GEO_ERR_UNSUPPORTED naming the option that brings it; tests/cli/
 * test_install.sh compares the lines with the build's backends.txt. Any other
 * outcome fails. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <geo/geo.h>

static int report(const char *name, geo_status s)
{
    if (s == GEO_OK) {
        printf("%s=ON\n", name);
        return 0;
    }
    if (s == GEO_ERR_UNSUPPORTED && strstr(geo_last_error(), "GEO_WITH_")) {
        printf("%s=OFF\n", name);
        return 0;
    }
    fprintf(stderr, "%s: %s: %s\n", name, geo_status_name(s), geo_last_error());
    return 1;
}

/* A unit right tetrahedron, or one of its faces alone (a disk). */
static geo_mesh *tetrahedron(uint32_t faces)
{
    static const float corners[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    static const uint32_t indices[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    geo_mesh *mesh;
    if (geo_mesh_create(NULL, &mesh))
        return NULL;
    for (int i = 0; i < 4; i++)
        geo_mesh_add_vertex(mesh, corners[i][0], corners[i][1], corners[i][2], NULL);
    if (geo_mesh_add_faces(mesh, indices, faces, 3)) {
        geo_mesh_destroy(mesh);
        return NULL;
    }
    return mesh;
}

int main(void)
{
    int failed = 0;

    /* geo/cgal.h */
    const double xy[] = {0, 0, 1, 0, 0, 1};
    const uint32_t rings[] = {0, 3};
    uint32_t *triangles, triangle_count, point_count;
    double *points;
    failed |= report("CGAL", geo_cgal_cdt(xy, rings, 1, NULL, &triangles, &triangle_count, &points, &point_count));
    free(triangles);
    free(points);

    /* geo/cgal_uv.h */
    geo_mesh *disk = tetrahedron(1);
    if (!disk)
        return 1;
    failed |= report("CGAL_UV", geo_cgal_uv_lscm(disk));
    geo_mesh_destroy(disk);

    /* geo/opensubdiv.h */
    const float quad[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const uint32_t offsets[] = {0, 4}, corners[] = {0, 1, 2, 3};
    geo_subdivision_result refined;
    failed |= report("OPENSUBDIV", geo_opensubdiv_refine(0, 1, false, 4, quad, 1, offsets, corners, NULL, &refined));
    geo_subdivision_result_free(&refined);

    /* geo/draco.h */
    geo_mesh *mesh = tetrahedron(4);
    if (!mesh)
        return 1;
    void *data;
    size_t size;
    failed |= report("DRACO", geo_draco_encode(mesh, NULL, &data, &size, NULL));
    geo_draco_free(data);

    /* geo/lod_peer.h */
    geo_lod_options options = geo_lod_options_default();
    options.target_triangles = 2;
    failed |= report("OPENMESH", geo_lod_peer_simplify(mesh, GEO_LOD_BACKEND_OPENMESH, &options, NULL));
    geo_mesh_destroy(mesh);

    /* geo/scene.h: the glTF reader */
    static const char gltf[] = "{\"asset\":{\"version\":\"2.0\"}}";
    geo_scene *scene = NULL;
    failed |= report("GLTF", geo_scene_read_memory(gltf, sizeof gltf - 1, "empty.gltf", NULL, &scene, NULL));
    geo_scene_destroy(scene);
    return failed;
}
