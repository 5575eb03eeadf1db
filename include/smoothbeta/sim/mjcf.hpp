// Pieces of a MuJoCo model (MJCF XML) that the simulated world is assembled from: the table
// and lights (world.hpp), an object of the library (objects.hpp) or of a user's file, the hand
// (hand.hpp). Each piece fills the sections it needs; World concatenates them section by
// section into one <mujoco> document, compiled from memory (MuJoCo's virtual file system).
//
// Conventions every piece follows, so that pieces written apart fit together:
//   - metres, kilograms, seconds; z points up; the table's top surface is the plane z = 0, and
//     an object's piece places it resting on that plane, centred on x = y = 0;
//   - an object's root body is named "object" and carries a free joint; its geoms are named
//     "object_<part>" (segmentation reports bodies, depth and grasps work on geoms);
//   - the hand's names all start with "hand"; nothing else uses that prefix;
//   - asset names (textures, materials, meshes) start with the piece's own prefix ("object_",
//     "hand_", "world_") so that two pieces never define the same asset.
#pragma once

#include <string>
#include <vector>

namespace smoothbeta::sim {

// A file an MJCF piece refers to by name (a PNG texture, an STL or OBJ mesh): its bytes are
// added to the virtual file system the model is compiled from, so nothing touches the disk.
struct MjcfFile {
  std::string name;   // as the XML refers to it, e.g. "object_spiral.png"
  std::string bytes;  // the file's contents
};

// The children of each top-level MJCF section (without the enclosing tags).
struct MjcfParts {
  std::string asset;
  std::string worldbody;
  std::string actuator;
  std::string contact;
  std::string equality;
  std::string sensor;
  std::string defaults;  // children of <default>
  std::vector<MjcfFile> files;

  MjcfParts& operator+=(const MjcfParts& other) {
    asset += other.asset;
    worldbody += other.worldbody;
    actuator += other.actuator;
    contact += other.contact;
    equality += other.equality;
    sensor += other.sensor;
    defaults += other.defaults;
    files.insert(files.end(), other.files.begin(), other.files.end());
    return *this;
  }
};

}  // namespace smoothbeta::sim
