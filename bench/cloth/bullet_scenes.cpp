// The peer: Bullet 3.24 soft bodies (Debian libbullet-dev, single precision), same scenes.
#include <btBulletDynamicsCommon.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>

#include <memory>
#include <vector>

#include "scenes.hpp"

namespace figurine::bench {

namespace {

// Settings: one 1/60 s internal step per frame, 8 position iterations, structural + shear
// (CreatePatch gendiags) links at full stiffness, bending links (distance 2) at stiffness 0.5,
// damping 0.005, friction 0.5, soft-rigid collision by signed distance field (SDF_RS, Bullet's
// default), collision margin 2 cm (5 mm lets 2,200 of 4,096 particles sink up to 10 cm into the
// sphere; 2 cm halves that; more substeps or iterations help less than they cost), no
// self-collision (Bullet's CL_SELF on a 64² patch is far slower).
constexpr int kPositionIterations = 8;
constexpr float kBendStiffness = 0.5f;
constexpr float kDamping = 0.005f;
constexpr float kFriction = 0.5f;
constexpr float kMargin_m = 0.02f;

class BulletRun final : public ClothRun {
 public:
  explicit BulletRun(const SceneSpec& scene) {
    m_config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
    m_dispatcher = std::make_unique<btCollisionDispatcher>(m_config.get());
    m_broadphase = std::make_unique<btDbvtBroadphase>();
    m_constraint_solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    m_world = std::make_unique<btSoftRigidDynamicsWorld>(m_dispatcher.get(), m_broadphase.get(),
                                                         m_constraint_solver.get(), m_config.get());
    m_world->setGravity(btVector3(0, -9.81f, 0));
    btSoftBodyWorldInfo& info = m_world->getWorldInfo();
    info.m_gravity = btVector3(0, -9.81f, 0);
    info.air_density = 1.2f;
    info.m_dispatcher = m_dispatcher.get();
    info.m_broadphase = m_broadphase.get();
    info.m_sparsesdf.Initialize();

    if (scene.kind == SceneKind::kDrape) {
      m_sphere_shape = std::make_unique<btSphereShape>(kSphereRadius_m);
      btRigidBody::btRigidBodyConstructionInfo ci(0.0f, nullptr, m_sphere_shape.get());
      ci.m_friction = kFriction;
      m_sphere = std::make_unique<btRigidBody>(ci);
      m_world->addRigidBody(m_sphere.get());
    }
    const float y = startHeight_m(scene);
    const float h = 0.5f * kClothSize_m;
    const int fixeds = scene.kind == SceneKind::kHang ? (1 + 2) : 0;  // corners 00 and 10
    m_body = btSoftBodyHelpers::CreatePatch(info, btVector3(-h, y, -h), btVector3(h, y, -h),
                                            btVector3(-h, y, h), btVector3(h, y, h), scene.n,
                                            scene.n, fixeds, true);
    btSoftBody::Material* bend = m_body->appendMaterial();
    bend->m_kLST = kBendStiffness;
    m_body->generateBendingConstraints(2, bend);
    m_body->m_cfg.piterations = kPositionIterations;
    m_body->m_cfg.kDP = kDamping;
    m_body->m_cfg.kDF = kFriction;
    m_body->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
    m_body->getCollisionShape()->setMargin(kMargin_m);
    m_body->setTotalMass(kDensity_kg_m2 * kClothSize_m * kClothSize_m, true);
    // setTotalMass gives every node a mass again, the pinned corners included: pin them after.
    if (scene.kind == SceneKind::kHang)
      for (unsigned pin : hangPins(scene)) m_body->setMass(static_cast<int>(pin), 0.0f);
    m_world->addSoftBody(m_body);
    m_x.resize(static_cast<std::size_t>(m_body->m_nodes.size()));
    copy();
  }
  ~BulletRun() override {
    m_world->removeSoftBody(m_body);
    delete m_body;
    if (m_sphere) m_world->removeRigidBody(m_sphere.get());
  }
  bool stepFrame() override {
    m_world->stepSimulation(kFrame_s, 1, kFrame_s);
    copy();
    return true;
  }
  std::span<const glm::vec3> positions() override { return m_x; }

 private:
  void copy() {
    for (int k = 0; k < m_body->m_nodes.size(); ++k) {
      const btVector3& p = m_body->m_nodes[k].m_x;
      m_x[static_cast<std::size_t>(k)] = glm::vec3(p.x(), p.y(), p.z());
    }
  }
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> m_config;
  std::unique_ptr<btCollisionDispatcher> m_dispatcher;
  std::unique_ptr<btBroadphaseInterface> m_broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> m_constraint_solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> m_world;
  std::unique_ptr<btSphereShape> m_sphere_shape;
  std::unique_ptr<btRigidBody> m_sphere;
  btSoftBody* m_body = nullptr;
  std::vector<glm::vec3> m_x;
};

}  // namespace

std::unique_ptr<ClothRun> makeBulletRun(const SceneSpec& scene) {
  return std::make_unique<BulletRun>(scene);
}

std::string bulletSettings() {
  return "Bullet 3.24 btSoftRigidDynamicsWorld, 1 step of 1/60 s per frame, piterations 8, "
         "structural+shear links stiffness 1, bending links (distance 2) stiffness 0.5, kDP 0.005, "
         "kDF 0.5, SDF_RS collisions, margin 2 cm, air density 1.2, no self-collision";
}

}  // namespace figurine::bench
