#include "turbo/error.h"
#include "turbo/preset.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <gtest/gtest.h>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cstdio>
#include <fstream>
#include <sstream>

using namespace turbo;

namespace {

const LayerStack& rotor_stack() {
    static const LayerStack st = [] {
        SourceOptions o;
        o.layers = 11;
        return build_source(BladeSurface(generate_blade(preset("rotor88"))), o);
    }();
    return st;
}

std::string bytes_of(const LayerStack& st) {
    std::ostringstream os;
    write_stack(os, st);
    return os.str();
}

LayerStack parse(const std::string& bytes) {
    std::istringstream in(bytes);
    return read_stack(in, "test.om");
}

}  // namespace

TEST(StackIO, RoundTripIsByteIdentical) {
    const std::string a = bytes_of(rotor_stack());
    const LayerStack back = parse(a);
    const std::string b = bytes_of(back);
    EXPECT_EQ(a.size(), b.size());
    EXPECT_TRUE(a == b);
    // And the content is the same.
    const LayerStack& st = rotor_stack();
    ASSERT_EQ(back.layer_count(), st.layer_count());
    EXPECT_EQ(back.mesh().n_vertices(), st.mesh().n_vertices());
    EXPECT_EQ(back.mesh().n_faces(), st.mesh().n_faces());
    EXPECT_EQ(back.source_layer, st.source_layer);
    EXPECT_EQ(back.settings, st.settings);
    for (int k = 0; k < st.layer_count(); ++k) {
        EXPECT_EQ(back.layer(k).span, st.layer(k).span);
        EXPECT_EQ(back.layer(k).interior_set, st.layer(k).interior_set);
        EXPECT_EQ(back.layer(k).ogrid.nodes, st.layer(k).ogrid.nodes);
        for (const auto v : st.mesh().vertices()) {
            const Vec2 p = st.point(k, v), q = back.point(k, v);
            if (std::isnan(p.x()))
                EXPECT_TRUE(std::isnan(q.x()));
            else
                EXPECT_EQ(p, q);
        }
    }
    for (const auto v : st.mesh().vertices()) {
        EXPECT_EQ(back.role(v), st.role(v));
        EXPECT_EQ(back.partner(v), st.partner(v));
    }
    // A stack read back still writes after a copy.
    const LayerStack copy = back;
    EXPECT_TRUE(bytes_of(copy) == a);
}

// read_stack reads to the end of its stream whatever the stream's exception mask, and leaves it
// at its end with the mask given back and its fail and eof bits clear; from bytes, from a
// stream and from a file (one read of its size), the same stack.
// One name for stdin in every message: "" and "-" read from it.
TEST(StackIO, StdinIsNamedAlike) {
    EXPECT_EQ(input_name(""), "<stdin>");
    EXPECT_EQ(input_name("-"), "<stdin>");
    EXPECT_EQ(input_name("a/b.om"), "a/b.om");
    EXPECT_EQ(input_name("--"), "--");
}

TEST(StackIO, ReadingLeavesTheStreamAtItsEndUnfailed) {
    const std::string a = bytes_of(rotor_stack());
    std::istringstream in(a + "");
    in.exceptions(std::ios::failbit | std::ios::eofbit | std::ios::badbit);
    const LayerStack from_stream = read_stack(in, "test.om");
    EXPECT_EQ(in.exceptions(), std::ios::failbit | std::ios::eofbit | std::ios::badbit);
    EXPECT_TRUE(in.good());
    in.exceptions(std::ios::goodbit);
    EXPECT_EQ(in.get(), std::char_traits<char>::eof());  // at its end
    EXPECT_TRUE(bytes_of(from_stream) == a);
    EXPECT_TRUE(bytes_of(read_stack_bytes(a, "test.om")) == a);
    const std::string path = ::testing::TempDir() + "stack_io_read.om";
    {
        std::ofstream f(path, std::ios::binary);
        f.write(a.data(), static_cast<std::streamsize>(a.size()));
    }
    EXPECT_TRUE(read_file_bytes(path) == a);
    EXPECT_TRUE(bytes_of(read_stack_file(path)) == a);
    std::remove(path.c_str());
    EXPECT_THROW(read_stack_file(::testing::TempDir()), IOError);  // a directory
    EXPECT_THROW(read_stack_file(path), IOError);                  // gone
}

TEST(StackIO, TruncatedFilesAreRefused) {
    const std::string a = bytes_of(rotor_stack());
    for (std::size_t cut :
         {a.size() - 1, a.size() - 100, a.size() / 2, a.size() / 10, std::size_t(40), std::size_t(3)}) {
        EXPECT_THROW(parse(a.substr(0, cut)), InvalidInputError) << "cut at " << cut;
    }
}

TEST(StackIO, CorruptionIsDetected) {
    const std::string good = bytes_of(rotor_stack());
    // A flipped byte anywhere (connectivity, coordinates, header) is refused before OpenMesh
    // parses the file.
    for (std::size_t at : {std::size_t(20), std::size_t(200), good.size() / 3, good.size() / 2, good.size() - 3}) {
        std::string a = good;
        a[at] ^= 0x5a;
        EXPECT_THROW(parse(a), InvalidInputError) << "byte " << at;
    }
}

TEST(StackIO, MultiLineProvenanceStaysOneHeaderLine) {
    LayerStack st = rotor_stack();
    st.blade_file = "a\nchecksum ffff\nstrange.blade";
    const LayerStack back = parse(bytes_of(st));
    EXPECT_EQ(back.blade_file, "a checksum ffff strange.blade");
}

TEST(StackIO, ForeignFilesAreRefused) {
    EXPECT_THROW(parse(""), InvalidInputError);
    EXPECT_THROW(parse("OFF\n3 1 0\n"), InvalidInputError);
    EXPECT_THROW(parse(std::string("\x89PNG\r\n\x1a\n", 8)), InvalidInputError);
    // A plain OpenMesh file without the stack's properties.
    TriMesh m;
    const auto a = m.add_vertex({0, 0, 0}), b = m.add_vertex({1, 0, 0}), c = m.add_vertex({0, 1, 0});
    m.add_face(a, b, c);
    std::ostringstream os;
    OpenMesh::IO::write_mesh(m, os, ".om", OpenMesh::IO::Options::Binary);
    try {
        parse(os.str());
        ADD_FAILURE() << "accepted a plain OpenMesh file";
    } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find("not a libturbo stack"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("test.om", 0), 0u);
    }
}

TEST(StackIO, OffLayerLiesOnItsSurface) {
    const LayerStack& st = rotor_stack();
    std::ostringstream os;
    write_layer_off(os, st, st.source_layer, OffOptions{true});
    std::istringstream in(os.str());
    std::string head;
    std::size_t nv = 0, nf = 0, ne = 0;
    in >> head >> nv >> nf >> ne;
    EXPECT_EQ(head, "OFF");
    EXPECT_EQ(nv, st.mesh().n_vertices() + static_cast<std::size_t>(st.ni() * (st.nj() - 1)));
    EXPECT_EQ(nf, st.mesh().n_faces() + static_cast<std::size_t>(st.ni() * (st.nj() - 1)));
    const LayerSurface surf = st.surface(st.source_layer);
    for (const auto v : st.mesh().vertices()) {
        Vec3 p;
        in >> p.x() >> p.y() >> p.z();
        const Vec2 q = surf.from_3d(p, st.point(st.source_layer, v).y());
        EXPECT_NEAR((q - st.point(st.source_layer, v)).norm(), 0.0, 1e-12);
    }
    EXPECT_THROW(write_layer_off(os, st, 1, {}), InvalidInputError);   // interior unset
    EXPECT_THROW(write_layer_off(os, st, 99, {}), InvalidInputError);  // no such layer
}

// Behind a repaired checksum (what the fuzzer reaches): a stack whose end chunk was cut off is
// refused by name, whatever its last bytes happen to be.
TEST(StackIO, MissingEndChunkIsRefusedBehindTheChecksum) {
    const std::string good = bytes_of(rotor_stack());
    ASSERT_GE(good.size(), 2u);
    // OpenMesh's end chunk: a 2-byte chunk header with entity 7 (bits 2 .. 4), last in the file.
    ASSERT_EQ((static_cast<unsigned char>(good[good.size() - 2]) >> 2) & 7u, 7u);
    for (unsigned char filler : {0x00, 0x1c, 0xff}) {
        std::string a = good.substr(0, good.size() - 2);
        // The last position or property bytes, whatever they are, must not pass as the end.
        a[a.size() - 2] = static_cast<char>(filler);
        detail::repair_stack_header(a);
        try {
            parse(a);
            ADD_FAILURE() << "accepted a stack without its end chunk (filler " << int(filler) << ")";
        } catch (const InvalidInputError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("test.om", 0), 0u) << e.what();
            EXPECT_NE(std::string(e.what()).find("no end chunk"), std::string::npos) << e.what();
        }
    }
}
