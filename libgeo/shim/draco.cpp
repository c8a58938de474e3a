// Draco encode/decode behind the C API in geo/draco.h.
//
// The encoder is set up exactly as the draco_encoder tool sets it up
// (quantisation per attribute, speed = 10 - level for both encoder and
// decoder, duplicate attribute values merged as draco's own loaders do), so
// the same mesh at the same settings gives the same bytes as the tool.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"

extern "C" {
#include "geo/draco.h"
#include "internal/draco_io.h"
#include "internal/error.h"
}

namespace {

int bits_or(int bits, int fallback) { return bits ? bits : fallback; }

// Adds a per-point attribute whose value i is vertex i's (identity mapping).
void add_attribute(draco::Mesh &mesh, draco::GeometryAttribute::Type type, const float *values, int components,
                   uint32_t count)
{
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, static_cast<int8_t>(components), draco::DT_FLOAT32, false,
            sizeof(float) * components, 0);
    int id = mesh.AddAttribute(ga, true, count);
    draco::PointAttribute *pa = mesh.attribute(id);
    for (uint32_t i = 0; i < count; i++)
        pa->SetAttributeValue(draco::AttributeValueIndex(i), values + static_cast<size_t>(i) * components);
}

// Reads attribute `type` of every point into `out` (count * components floats).
bool read_attribute(const draco::Mesh &mesh, draco::GeometryAttribute::Type type, int components, float *out)
{
    const draco::PointAttribute *pa = mesh.GetNamedAttribute(type);
    if (!pa || pa->num_components() < components)
        return false;
    for (uint32_t p = 0; p < mesh.num_points(); p++) {
        draco::AttributeValueIndex v = pa->mapped_index(draco::PointIndex(p));
        if (v.value() >= pa->size())
            return false;
        if (!pa->ConvertValue<float>(v, static_cast<int8_t>(components), out + static_cast<size_t>(p) * components))
            return false;
    }
    return true;
}

geo_status check_bits(const char *what, int bits)
{
    if (bits < 1 || bits > 30)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "draco: %s quantisation must be 1..30 bits, not %d", what, bits);
    return GEO_OK;
}

// libdraco allocates for the counts a file declares before it notices that
// the data cannot hold them (a 40-byte file can ask for 6 GB). This reads the
// declared counts of the current bitstream (2.2) with its own bounds checks,
// following draco's PointCloudDecoder::Decode, so they can be checked first.
struct Reader {
    const unsigned char *p, *end;
    bool byte(uint32_t *v)
    {
        if (p >= end)
            return false;
        *v = *p++;
        return true;
    }
    bool skip(uint32_t n)
    {
        if (static_cast<size_t>(end - p) < n)
            return false;
        p += n;
        return true;
    }
    bool varint(uint64_t *v)
    {
        *v = 0;
        for (int shift = 0; shift < 64; shift += 7) {
            uint32_t b;
            if (!byte(&b))
                return false;
            *v |= static_cast<uint64_t>(b & 0x7f) << shift;
            if (!(b & 0x80))
                return true;
        }
        return false;
    }
    bool metadata(int depth) // draco's MetadataDecoder::DecodeMetadata
    {
        uint64_t entries, subs;
        if (depth > 64 || !varint(&entries))
            return false;
        for (uint64_t i = 0; i < entries; i++) {
            uint32_t key, value;
            if (!byte(&key) || !skip(key) || !byte(&value) || !skip(value))
                return false;
        }
        if (!varint(&subs))
            return false;
        for (uint64_t i = 0; i < subs; i++) {
            uint32_t name;
            if (!byte(&name) || !skip(name) || !metadata(depth + 1))
                return false;
        }
        return true;
    }
};

// Declared faces and points, or false when the layout is not one this knows
// (older bitstreams): then draco's own checks are all there is.
bool declared_counts(const void *data, size_t size, uint64_t *faces, uint64_t *points)
{
    Reader r{static_cast<const unsigned char *>(data), static_cast<const unsigned char *>(data) + size};
    uint32_t major, minor, type, method, flags_lo, flags_hi;
    if (size < 11 || std::memcmp(data, "DRACO", 5) != 0 || !r.skip(5) || !r.byte(&major) || !r.byte(&minor) ||
        !r.byte(&type) || !r.byte(&method) || !r.byte(&flags_lo) || !r.byte(&flags_hi))
        return false;
    if (major != 2 || minor != 2 || type != 1)
        return false;
    if ((flags_lo | flags_hi << 8) & 0x8000) { // metadata: per-attribute, then the geometry's
        uint64_t count, id;
        if (!r.varint(&count))
            return false;
        for (uint64_t i = 0; i < count; i++)
            if (!r.varint(&id) || !r.metadata(0))
                return false;
        if (!r.metadata(0))
            return false;
    }
    if (method == 1) { // Edgebreaker: traversal type, vertices, faces
        uint32_t traversal;
        return r.byte(&traversal) && r.varint(points) && r.varint(faces);
    }
    if (method == 0) // sequential: faces, points
        return r.varint(faces) && r.varint(points);
    return false;
}

} // namespace

extern "C" geo_status geo_draco_encode(const geo_mesh *m, const geo_draco_options *options, void **data,
                                       size_t *size, geo_draco_stats *stats)
{
    *data = nullptr;
    *size = 0;
    geo_draco_options o = options ? *options : geo_draco_options_default();
    int qp = bits_or(o.position_bits, 11), qt = bits_or(o.uv_bits, 10), qn = bits_or(o.normal_bits, 8);
    int level = o.compression_level == GEO_DRACO_LEVEL_FASTEST ? 0 : o.compression_level ? o.compression_level : 7;
    geo_status s;
    if ((s = check_bits("position", qp)) || (s = check_bits("uv", qt)) || (s = check_bits("normal", qn)))
        return s;
    if (level < 0 || level > 10)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "draco: compression level must be 0..10, not %d", level);
    if ((s = geo_mesh_check(m)))
        return s;
    if (m->vertex_count == 0 || m->face_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "draco: cannot encode a mesh without faces");
    try {
        draco::Mesh dm;
        dm.set_num_points(m->vertex_count);
        add_attribute(dm, draco::GeometryAttribute::POSITION, m->positions, 3, m->vertex_count);
        if (m->uvs && !o.no_uvs)
            add_attribute(dm, draco::GeometryAttribute::TEX_COORD, m->uvs, 2, m->vertex_count);
        if (m->normals && !o.no_normals)
            add_attribute(dm, draco::GeometryAttribute::NORMAL, m->normals, 3, m->vertex_count);
        uint64_t triangles = geo_mesh_triangle_count(m);
        if (triangles > UINT32_MAX / 3)
            return geo_fail(GEO_ERR_LIMIT, "draco: %llu triangles are too many", (unsigned long long)triangles);
        dm.SetNumFaces(static_cast<size_t>(triangles));
        uint32_t t = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            uint32_t n = geo_mesh_face_size(m, f);
            for (uint32_t i = 1; i + 1 < n; i++) // fan from the first corner (§4.13)
                dm.SetFace(draco::FaceIndex(t++), {{draco::PointIndex(c[0]), draco::PointIndex(c[i]),
                                                    draco::PointIndex(c[i + 1])}});
        }
        // draco's loaders merge equal values before encoding; doing the same
        // keeps sizes comparable with files made by draco_encoder.
        if (!dm.DeduplicateAttributeValues())
            return geo_fail(GEO_ERR_INVALID_DATA, "draco: cannot merge attribute values");
        dm.DeduplicatePointIds();

        draco::Encoder encoder;
        encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, qp);
        encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, qt);
        encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, qn);
        encoder.SetAttributeQuantization(draco::GeometryAttribute::GENERIC, 8);
        int speed = 10 - level;
        encoder.SetSpeedOptions(speed, speed);
        draco::EncoderBuffer buffer;
        draco::Status st = encoder.EncodeMeshToBuffer(dm, &buffer);
        if (!st.ok())
            return geo_fail(GEO_ERR_INVALID_DATA, "draco: encoding failed: %s", st.error_msg());
        void *copy = std::malloc(buffer.size() ? buffer.size() : 1);
        if (!copy)
            return geo_fail_oom();
        std::memcpy(copy, buffer.data(), buffer.size());
        *data = copy;
        *size = buffer.size();
        if (stats) {
            stats->bytes = buffer.size();
            stats->vertices = dm.num_points();
            stats->triangles = dm.num_faces();
            stats->bits_per_vertex = dm.num_points() ? 8.0 * buffer.size() / dm.num_points() : 0.0;
        }
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "draco: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "draco: encoding failed (unknown exception)");
    }
}

extern "C" void geo_draco_free(void *data) { std::free(data); }

extern "C" geo_status geo_draco_decode_into(const void *data, size_t size, const char *name,
                                            uint64_t memory_limit, geo_mesh *mesh)
{
    if (!name)
        name = "<memory>";
    if (!memory_limit)
        memory_limit = static_cast<uint64_t>(16) << 30;
    uint64_t faces = 0, points = 0;
    // draco's corner table, its mesh and ours: well under 64 bytes a face and a point
    if (declared_counts(data, size, &faces, &points) &&
        (faces > (UINT32_MAX / 3) || points > UINT32_MAX || 64 * (faces + points) > memory_limit))
        return geo_fail(GEO_ERR_LIMIT, "%s: Draco header declares %llu faces and %llu points, over the memory limit "
                        "(%llu bytes)", name, (unsigned long long)faces, (unsigned long long)points,
                        (unsigned long long)memory_limit);
    try {
        draco::DecoderBuffer buffer;
        buffer.Init(static_cast<const char *>(data), size);
        auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
        if (!type.ok())
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: not a Draco file: %s", name, type.status().error_msg());
        if (type.value() != draco::TRIANGULAR_MESH)
            return geo_fail(GEO_ERR_UNSUPPORTED, "%s: Draco point clouds are not meshes", name);
        draco::Decoder decoder;
        auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
        if (!decoded.ok())
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: corrupt Draco data: %s", name, decoded.status().error_msg());
        std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
        if (!dm)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: corrupt Draco data", name);
        points = dm->num_points();
        faces = dm->num_faces();
        if (points > UINT32_MAX || faces > UINT32_MAX / 3)
            return geo_fail(GEO_ERR_LIMIT, "%s: %llu points, %llu faces are too many", name,
                            (unsigned long long)points, (unsigned long long)faces);
        uint32_t n = static_cast<uint32_t>(points);
        uint32_t first;
        geo_status s = geo_mesh_reserve(mesh, n, static_cast<uint32_t>(faces), static_cast<uint32_t>(faces) * 3);
        if (s || (s = geo_mesh_add_vertices(mesh, n, &first)))
            return s;
        if (!read_attribute(*dm, draco::GeometryAttribute::POSITION, 3, mesh->positions))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: Draco mesh without valid positions", name);
        unsigned attrs = 0;
        if (dm->GetNamedAttribute(draco::GeometryAttribute::NORMAL))
            attrs |= GEO_ATTR_NORMAL;
        if (dm->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD))
            attrs |= GEO_ATTR_UV;
        if (attrs && (s = geo_mesh_enable_attributes(mesh, attrs)))
            return s;
        if ((attrs & GEO_ATTR_NORMAL) && !read_attribute(*dm, draco::GeometryAttribute::NORMAL, 3, mesh->normals))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: invalid Draco normals", name);
        if ((attrs & GEO_ATTR_UV) && !read_attribute(*dm, draco::GeometryAttribute::TEX_COORD, 2, mesh->uvs))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: invalid Draco texture coordinates", name);
        for (uint32_t f = 0; f < faces; f++) {
            const draco::Mesh::Face &face = dm->face(draco::FaceIndex(f));
            uint32_t c[3] = {face[0].value(), face[1].value(), face[2].value()};
            if (c[0] >= n || c[1] >= n || c[2] >= n)
                return geo_fail(GEO_ERR_INVALID_DATA, "%s: Draco face %u refers to point %u of %u", name, f,
                                c[0] >= n ? c[0] : c[1] >= n ? c[1] : c[2], n);
            if ((s = geo_mesh_add_face(mesh, c, 3)))
                return s;
        }
        return geo_mesh_check(mesh);
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: corrupt Draco data: %s", name, e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: corrupt Draco data (unknown exception)", name);
    }
}

extern "C" bool geo_draco_available(void) { return true; }

extern "C" geo_status geo_draco_decode(const void *data, size_t size, const char *name,
                                       const geo_read_options *options, geo_mesh **out)
{
    *out = nullptr;
    geo_mesh *mesh;
    geo_status s = geo_mesh_create(options ? options->allocator : nullptr, &mesh);
    if (s)
        return s;
    s = geo_draco_decode_into(data, size, name, options ? options->memory_limit : 0, mesh);
    if (s) {
        geo_mesh_destroy(mesh);
        return s;
    }
    *out = mesh;
    return GEO_OK;
}
