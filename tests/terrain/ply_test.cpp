// The PLY reader: ascii and binary files (written here) with the vertex coordinates in any order
// and any type, other properties and elements (face lists) skipped before and after the
// vertices; malformed files refused with the line or the element and the reason.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "support/test_support.hpp"
#include "vtolpilot/terrain/terrain_map.hpp"

namespace vtol {
namespace {

// Appends v's bytes, little or big endian (this host is little endian, as the targets).
template <class T>
void put(std::string& out, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(b, sizeof(T));
}

Expected<std::vector<TerrainPoint>> load_text(const std::string& content, double sigma_m = 0.05,
                                              TimeUs t_us = 0) {
  test::TempDir tmp;
  test::write_file(tmp.file("map.ply"), content);
  return load_ply(tmp.file("map.ply"), sigma_m, t_us);
}

// The load's error message (empty when it loaded).
std::string error_of(const std::string& content) {
  const auto r = load_text(content);
  return r ? std::string() : r.error().message;
}

TEST(Ply, AsciiVerticesInAnyOrderWithOtherPropertiesAndFaces) {
  // GIVEN an ascii PLY with comments, vertices as (z, red, x, y) of mixed types, CRLF lines,
  // and faces (a list property) after the vertices
  const std::string ply =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment made by the terrain test\r\n"
      "obj_info a 2 x 2 patch\r\n"
      "element vertex 3\r\n"
      "property double z\r\n"
      "property uchar red\r\n"
      "property float x\r\n"
      "property int y\r\n"
      "element face 2\r\n"
      "property list uchar int vertex_indices\r\n"
      "end_header\r\n"
      "1.5 255 0.25 -3\r\n"
      "2.5 0 1e1 4\r\n"
      "-0.5 12 -7.75 0\r\n"
      "3 0 1 2\r\n"
      "4 0 1 2 0\r\n";
  // WHEN loaded with σ 5 cm at t = 42 µs
  const auto r = load_text(ply, 0.05, 42);
  // THEN three points, x y z taken as north east down
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].p_ned_m, Eigen::Vector3d(0.25, -3, 1.5));
  EXPECT_EQ((*r)[1].p_ned_m, Eigen::Vector3d(10, 4, 2.5));
  EXPECT_EQ((*r)[2].p_ned_m, Eigen::Vector3d(-7.75, 0, -0.5));
  EXPECT_DOUBLE_EQ((*r)[2].sigma_m, 0.05);
  EXPECT_EQ((*r)[2].t_us, 42);
}

std::string binary_ply(bool big_endian, int vertices) {
  std::string out = std::string("ply\nformat ") +
                    (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\n"
                    "comment a camera element before the vertices, with a list\n"
                    "element camera 1\n"
                    "property list uchar float intrinsics\n"
                    "property ushort id\n"
                    "element vertex " +
                    std::to_string(vertices) +
                    "\n"
                    "property float nx\n"
                    "property double y\n"
                    "property double x\n"
                    "property float z\n"
                    "property list uchar uint tracks\n"
                    "element face 1\n"
                    "property list uchar int vertex_indices\n"
                    "end_header\n";
  // camera: 4 floats, id 7
  put<std::uint8_t>(out, 4);
  for (float f : {500.0f, 500.0f, 320.0f, 240.0f}) put(out, f, big_endian);
  put<std::uint16_t>(out, 7, big_endian);
  for (int i = 0; i < vertices; ++i) {
    put(out, 0.5f, big_endian);                                // nx
    put(out, 100.0 + i, big_endian);                           // y (east)
    put(out, -20.0 - 0.5 * i, big_endian);                     // x (north)
    put(out, static_cast<float>(i % 3), big_endian);           // z (down)
    put<std::uint8_t>(out, static_cast<std::uint8_t>(i % 4));  // tracks: i % 4 uints
    for (int k = 0; k < i % 4; ++k) put(out, static_cast<std::uint32_t>(k), big_endian);
  }
  put<std::uint8_t>(out, 3);
  for (int v : {0, 1, 2}) put(out, v, big_endian);
  return out;
}

TEST(Ply, BinaryLittleEndianSkipsElementsAndListsAroundTheVertices) {
  // GIVEN a binary little-endian PLY: a camera element (with a list) before 50 vertices of
  // double x, y and float z among other properties (one of them a list), faces after
  const auto r = load_text(binary_ply(false, 50));
  // WHEN loaded THEN every vertex in order with its coordinates
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->size(), 50u);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ((*r)[static_cast<std::size_t>(i)].p_ned_m,
              Eigen::Vector3d(-20.0 - 0.5 * i, 100.0 + i, static_cast<double>(i % 3)))
        << i;
  }
}

TEST(Ply, BinaryBigEndianReadsTheSame) {
  const auto little = load_text(binary_ply(false, 20));
  const auto big = load_text(binary_ply(true, 20));
  ASSERT_TRUE(little && big) << (big ? "" : big.error().message);
  ASSERT_EQ(big->size(), 20u);
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ((*big)[i].p_ned_m, (*little)[i].p_ned_m) << i;
}

TEST(Ply, ALoadedMapGivesTheGround) {
  // GIVEN a flat 10 m × 10 m patch at z = 3 saved as ascii PLY
  std::string body;
  int n = 0;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j, ++n)
      body += std::to_string(0.5 * i - 5) + " " + std::to_string(0.5 * j - 5) + " 3\n";
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                          "\nproperty float x\nproperty float y\nproperty float z\nend_header\n" +
                          body;
  const auto points = load_text(ply);
  ASSERT_TRUE(points) << points.error().message;
  // WHEN added to a map THEN the ground is at 3 m
  TerrainMap map(TerrainMapOptions{});
  EXPECT_EQ(map.add(*points), static_cast<std::size_t>(n));
  const TerrainHeight h = map.estimate(Eigen::Vector2d(1, 1), 0);
  ASSERT_TRUE(h.valid);
  EXPECT_NEAR(h.ground_z_ned_m, 3.0, 1e-9);
}

TEST(Ply, ElementsWithoutPropertiesEndAtOnce) {
  // GIVEN 2^32 instances of an element with no properties, ascii and binary
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const std::string ply = std::string("ply\nformat ") + format +
                            " 1.0\nelement nothing 4294967296\nelement vertex 1\n"
                            "property uchar x\nproperty uchar y\nproperty uchar z\nend_header\n" +
                            (std::string(format) == "ascii" ? "1 2 3\n" : "\x01\x02\x03");
    // WHEN loaded THEN it reads the one vertex without stepping through the empty instances
    // (4·10⁹ empty steps before: work set by the header's claim, not by the file's size)
    const auto points = load_text(ply);
    ASSERT_TRUE(points) << format << ": " << points.error().message;
    ASSERT_EQ(points->size(), 1U) << format;
    EXPECT_EQ((*points)[0].p_ned_m, Eigen::Vector3d(1, 2, 3)) << format;
  }
}

TEST(Ply, MalformedFilesAreRefusedWithTheReason) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\n";
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  // GIVEN, one by one, files broken in the header and in the body
  struct Case {
    const char* what;
    std::string content;
    const char* expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"no magic", "plx\nformat ascii 1.0\nend_header\n", ":1: not a PLY file"},
      {"empty file", "", ":1: not a PLY file"},
      {"no end_header", head + xyz, "no end_header"},
      {"no format", "ply\nelement vertex 0\n" + xyz + "end_header\n", "no format line"},
      {"unknown format", "ply\nformat binary_middle_endian 1.0\nend_header\n",
       ":2: unknown format 'binary_middle_endian'"},
      {"version 2", "ply\nformat ascii 2.0\nend_header\n", ":2: unsupported version"},
      {"bad count", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n",
       ":3: element needs a name and a count"},
      {"property first", "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
       ":3: property before any element"},
      {"unknown type", head + "property float x\nproperty quad y\nend_header\n",
       ":5: unknown property type 'quad'"},
      {"unknown keyword", head + xyz + "colour red\nend_header\n",
       ":7: unknown header keyword 'colour'"},
      {"no z", head + "property float x\nproperty float y\nend_header\n1 2\n3 4\n",
       ":3: the vertex element has no z property"},
      {"x as a list",
       head + "property list uchar float x\nproperty float y\nproperty float z\n"
              "end_header\n",
       "vertex property x is a list"},
      {"no vertex", "ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no vertex element"},
      {"ascii too short", head + xyz + "end_header\n1 2 3\n4 5\n",
       ":9: the file ends in vertex 1 of 2"},
      {"ascii not a number", head + xyz + "end_header\n1 2 3\n4 five 6\n",
       ":9: 'five' is not a valid property y of vertex 1"},
      {"ascii fraction for an int",
       head + xyz +
           "element face 1\n"
           "property list uchar int vertex_indices\n"
           "end_header\n1 2 3\n4 5 6\n3 0 1.5 2\n",
       ":12: '1.5' is not a valid list item of vertex_indices of face 0"},
      {"ascii nan", head + xyz + "end_header\n1 2 3\n4 nan 6\n",
       "vertex 1: a coordinate is not finite"},
      // Found by ply_fuzz: a list count beyond its type (1e308 for a uchar) was cast to an
      // integer (undefined behaviour), and so were inf and a count too large for the type.
      {"ascii list count beyond its type",
       head + xyz + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" +
           "1 2 3\n4 5 6\n1e308 0 1 2\n",
       ":12: '1e308' is not a valid list count of vertex_indices of face 0"},
      {"ascii inf list count",
       head + xyz + "element face 1\nproperty list uchar int vertex_indices\nend_header\n" +
           "1 2 3\n4 5 6\ninf 0 1 2\n",
       "'inf' is not a valid list count"},
      {"ascii value beyond its type",
       head + xyz + "property uchar red\nend_header\n" + "1 2 3 0\n4 5 6 256\n",
       "'256' is not a valid property red of vertex 1"},
  };
  for (const Case& c : cases) {
    // WHEN loaded THEN refused, the message naming the file's line and what is wrong
    const std::string message = error_of(c.content);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.what << ": got '" << message << "'";
    EXPECT_NE(message.find("map.ply"), std::string::npos) << c.what;
  }
  // ... a binary file cut short, in the vertices and in the faces after them
  const std::string whole = binary_ply(false, 10);
  const std::string in_vertices = error_of(whole.substr(0, whole.size() - 40));
  EXPECT_NE(in_vertices.find("the file ends at byte"), std::string::npos) << in_vertices;
  EXPECT_NE(in_vertices.find("in vertex 9 of 10"), std::string::npos) << in_vertices;
  const std::string in_faces = error_of(whole.substr(0, whole.size() - 2));
  EXPECT_NE(in_faces.find("in face 0 of 1 (property vertex_indices)"), std::string::npos)
      << in_faces;
  // ... and a missing file
  const auto missing = load_ply("/nonexistent/map.ply", 0.05, 0);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace vtol
