// The simulated world: composition, compilation from memory, lookups, reset, errors.
#include "smoothbeta/sim/world.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/mujoco_errors.hpp"  // white-box: the handlers

namespace smoothbeta::sim {
namespace {

// A sphere of radius r resting on the table, as an object piece (mjcf.hpp conventions).
MjcfParts sphere_piece(double r) {
  MjcfParts parts;
  parts.worldbody = "<body name=\"object\" pos=\"0 0 " + std::to_string(r) +
                    "\"><freejoint/><geom name=\"object_ball\" type=\"sphere\" size=\"" +
                    std::to_string(r) + "\" mass=\"0.1\"/></body>\n";
  return parts;
}

// Expects `call` to throw E with a message containing `fragment`.
template <typename E, typename F>
void expect_throw_with(F call, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one mentioning '" << fragment << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MujocoErrors, BecomeExceptionsOnOneLine) {
  // MuJoCo's default handler prints "Press Enter to exit" and ends the process; before the
  // handlers, this test ended the test program.
  internal::install_mujoco_handlers();
  expect_throw_with<std::runtime_error>([] { mju_error("first line\nsecond\tline"); },
                                        "MuJoCo: first line second line");
  // An error raised inside MuJoCo's C code unwinds to us, and the memory it holds is ours.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  expect_throw_with<std::runtime_error>([&] { mj_makeEmptyFileVFS(vfs.get(), "empty.stl", 0); },
                                        "positive filesize");
  mj_deleteVFS(vfs.get());
}

TEST(WorldOptions, DefaultsAreValid) { EXPECT_NO_THROW(WorldOptions{}.validate()); }

TEST(WorldOptions, BadValuesNameTheField) {
  const auto bad = [](auto change, const std::string& field) {
    WorldOptions o;
    change(o);
    expect_throw_with<std::invalid_argument>([&] { o.validate(); }, field);
  };
  bad([](WorldOptions& o) { o.timestep = 0; }, "timestep");
  bad([](WorldOptions& o) { o.timestep = std::nan(""); }, "timestep");
  bad([](WorldOptions& o) { o.integrator = "leapfrog"; }, "integrator");
  bad([](WorldOptions& o) { o.cone = "round"; }, "cone");
  bad([](WorldOptions& o) { o.impratio = 0.5; }, "impratio");
  bad([](WorldOptions& o) { o.table_half_size.x() = -1; }, "table_half_size");
  bad([](WorldOptions& o) { o.table_rgba[3] = 2; }, "table_rgba");
  bad([](WorldOptions& o) { o.lights[0].direction.setZero(); }, "lights[0].direction");
  bad([](WorldOptions& o) { o.lights.resize(9); }, "at most 8 lights");
  bad([](WorldOptions& o) { o.znear = 20; }, "znear");
  bad([](WorldOptions& o) { o.render_slices = 2; }, "render_slices");
  bad([](WorldOptions& o) { o.settle_time = -1; }, "settle_time");
  WorldOptions o;
  o.timestep = -1;
  EXPECT_THROW(World({}, o), std::invalid_argument);
}

TEST(World, TableTopIsZeroAndTheObjectRestsOnIt) {
  World world({sphere_piece(0.05)});
  const mjModel* m = world.model();
  const int top = world.geom_id("world_table_top");
  const int table = world.body_id("world_table");
  EXPECT_EQ(m->geom_bodyid[top], table);
  EXPECT_NEAR(world.data()->geom_xpos[3 * top + 2] + m->geom_size[3 * top + 2], 0.0, 1e-12);
  ASSERT_GE(world.object_body(), 0);
  EXPECT_EQ(world.object_body(), world.body_id("object"));
  EXPECT_EQ(world.body_name(world.object_body()), "object");
  // After settling, the ball sits on the table: soft contacts let it sink a fraction of a mm.
  const double z = world.data()->xpos[3 * world.object_body() + 2];
  EXPECT_NEAR(z, 0.05, 1e-3);
  EXPECT_NEAR(world.data()->qvel[2], 0.0, 1e-3);
  EXPECT_NEAR(m->opt.timestep, 0.002, 1e-15);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_NEAR(m->stat.extent, 1.0, 1e-12);
}

TEST(World, XmlShowsEveryPieceAndTheWorldPieceFirst) {
  World world({sphere_piece(0.05)});
  const std::string& xml = world.xml();
  EXPECT_EQ(xml, compose_mjcf({sphere_piece(0.05)}, WorldOptions{}));
  const auto table = xml.find("world_table");
  const auto ball = xml.find("object_ball");
  ASSERT_NE(table, std::string::npos);
  ASSERT_NE(ball, std::string::npos);
  EXPECT_LT(table, ball);
  EXPECT_NE(xml.find("world_light0"), std::string::npos);
}

TEST(World, LookupsOfMissingNamesAreClear) {
  World world({});
  EXPECT_EQ(world.object_body(), -1);
  EXPECT_EQ(world.find_body("nothing"), -1);
  EXPECT_EQ(world.find_geom("nothing"), -1);
  expect_throw_with<std::invalid_argument>([&] { world.body_id("nothing"); }, "'nothing'");
  expect_throw_with<std::invalid_argument>([&] { world.geom_id("nothing"); }, "'nothing'");
  EXPECT_THROW(world.body_name(1000), std::invalid_argument);
  EXPECT_THROW(world.step(-1), std::invalid_argument);
}

TEST(World, ResetReturnsToTheSameStateBitForBit) {
  MjcfParts pieces = sphere_piece(0.05);
  pieces.worldbody +=
      "<body name=\"block\" pos=\"0.2 0 0.2\"><freejoint/>"
      "<geom type=\"box\" size=\"0.02 0.03 0.04\" mass=\"0.2\"/></body>\n";
  World world({pieces});
  const int nq = world.model()->nq;
  const std::vector<mjtNum> start(world.data()->qpos, world.data()->qpos + nq);
  world.step(300);  // the block falls and tumbles
  const std::vector<mjtNum> first(world.data()->qpos, world.data()->qpos + nq);
  world.reset();
  EXPECT_EQ(std::vector<mjtNum>(world.data()->qpos, world.data()->qpos + nq), start);
  world.step(300);
  EXPECT_EQ(std::vector<mjtNum>(world.data()->qpos, world.data()->qpos + nq), first);
  EXPECT_NE(first, start);
}

TEST(World, MovesKeepTheModelAndItsIdentity) {
  World a({sphere_piece(0.05)});
  World b({});
  EXPECT_NE(a.uid(), b.uid());
  const std::uint64_t uid = a.uid();
  const mjModel* model = a.model();
  World c(std::move(a));
  EXPECT_EQ(c.uid(), uid);
  EXPECT_EQ(c.model(), model);
  EXPECT_EQ(a.model(), nullptr);  // NOLINT: moved-from state is part of the contract
  b = std::move(c);
  EXPECT_EQ(b.uid(), uid);
  EXPECT_GE(b.object_body(), 0);
}

TEST(World, BadMjcfGivesMujocosMessage) {
  MjcfParts bad;
  bad.worldbody = "<body name=\"object\"><geom type=\"sphere\" size=\"x\"/></body>\n";
  expect_throw_with<std::runtime_error>([&] { World world({bad}); }, "MuJoCo could not compile");
  // MuJoCo's message has a line for the element too; ours keeps it on the same line.
  MjcfParts massless;
  massless.worldbody =
      "<body name=\"object\"><freejoint/><geom type=\"box\" size=\"0.02 0.02 0.03\" "
      "mass=\"1e-12\"/></body>\n";
  try {
    World world({massless});
    ADD_FAILURE() << "a body of 1e-12 kg was accepted";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find("Object name = object"), std::string::npos) << message;
  }
  MjcfParts unknown;
  unknown.worldbody = "<banana/>\n";
  expect_throw_with<std::runtime_error>([&] { World world({unknown}); }, "banana");
  // Two pieces that both define the object: MuJoCo's repeated-name error.
  expect_throw_with<std::runtime_error>(
      [&] {
        World world({sphere_piece(0.05), sphere_piece(0.03)});
      },
      "object");
  MjcfParts broken;
  broken.worldbody = "<body name=\"object\">\n";  // not closed
  EXPECT_THROW(World({broken}), std::runtime_error);
}

// A unit cube as an OBJ file, in memory.
std::string cube_obj(double h) {
  std::string obj;
  for (int i = 0; i < 8; ++i) {
    obj += "v " + std::to_string(i & 1 ? h : -h) + " " + std::to_string(i & 2 ? h : -h) + " " +
           std::to_string(i & 4 ? h : -h) + "\n";
  }
  obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return obj;
}

TEST(World, FilesOfAPieceAreReadFromMemory) {
  MjcfParts mesh;
  mesh.asset = "<mesh name=\"object_cube\" file=\"object_cube.obj\"/>\n";
  mesh.worldbody =
      "<body name=\"object\" pos=\"0 0 0.03\"><freejoint/>"
      "<geom name=\"object_cube\" type=\"mesh\" mesh=\"object_cube\"/></body>\n";
  mesh.files.push_back({"object_cube.obj", cube_obj(0.03)});
  World world({mesh});
  EXPECT_EQ(world.model()->nmesh, 1);
  // The mesh is the file's cube: its bounding sphere reaches the corners.
  EXPECT_NEAR(world.model()->geom_rbound[world.geom_id("object_cube")], 0.03 * std::sqrt(3.0),
              1e-6);

  MjcfParts twice = mesh;
  twice.files.push_back(mesh.files[0]);
  expect_throw_with<std::invalid_argument>([&] { World world({twice}); }, "object_cube.obj");
  MjcfParts empty = mesh;
  empty.files[0].bytes.clear();
  expect_throw_with<std::invalid_argument>([&] { World world({empty}); }, "is empty");
  MjcfParts missing = mesh;
  missing.files.clear();
  expect_throw_with<std::runtime_error>([&] { World world({missing}); }, "object_cube.obj");
}

}  // namespace
}  // namespace smoothbeta::sim
