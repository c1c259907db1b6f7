// Two frames in flight by two slots. Why two devices and not two slots of one: Mesa 22.3's
// lavapipe executes a command buffer on one queue thread (vertex stage, setup, binning) and waits
// there for its rasteriser threads at every pipeline barrier (and a frame needs one: the shadow
// map is written, then sampled, and the image is copied for readback). Within one device the
// next frame's binning therefore cannot start before this frame's rasterisation ends; with a
// device per slot it can (measured: skinned 100k at 1280 x 720, 1x, about 21 -> 14 ms per frame
// on 2 cores; bench/README.md). The cost is a second copy of every mesh and pipeline.
#include "two_slot_renderer.hpp"

#include <array>
#include <deque>
#include <string>
#include <utility>

namespace figurine::engine {
namespace {

using core::Result;
using core::Status;

class TwoSlotRenderer final : public Renderer {
 public:
  TwoSlotRenderer(std::unique_ptr<Renderer> a, std::unique_ptr<Renderer> b)
      : m_slots{std::move(a), std::move(b)} {}

  const DeviceInfo& device() const override { return m_slots[0]->device(); }
  bool hostSkinning() const override { return m_slots[0]->hostSkinning(); }
  glm::ivec2 extent() const override { return m_slots[0]->extent(); }

  Result<MeshHandle> createMesh(const MeshDesc& desc) override {
    FIG_RETURN_IF_ERROR(finishFrame());
    auto a = m_slots[0]->createMesh(desc);
    if (!a) return a.status();
    auto b = m_slots[1]->createMesh(desc);
    if (!b || b->id != a->id) {
      // Both slots allocate handles by the same rule from the same history, so they agree; a
      // mismatch is our bug, and the mesh must exist in both or in neither.
      (void)m_slots[0]->destroyMesh(*a);
      if (b) (void)m_slots[1]->destroyMesh(*b);
      return b ? Status::internal("two-slot renderer: the slots gave mesh handles " +
                                  std::to_string(a->id) + " and " + std::to_string(b->id))
               : b.status();
    }
    return a;
  }
  Status updateMesh(MeshHandle mesh, const MeshUpdate& update) override {
    FIG_RETURN_IF_ERROR(finishFrame());
    FIG_RETURN_IF_ERROR(
        m_slots[0]->updateMesh(mesh, update));  // validates: nothing changed on failure
    return m_slots[1]->updateMesh(mesh, update);
  }
  Status destroyMesh(MeshHandle mesh) override {
    FIG_RETURN_IF_ERROR(finishFrame());
    FIG_RETURN_IF_ERROR(m_slots[0]->destroyMesh(mesh));
    return m_slots[1]->destroyMesh(mesh);
  }
  std::uint32_t meshCount() const override { return m_slots[0]->meshCount(); }
  Status setLines(std::span<const LineStrip> lines) override {
    FIG_RETURN_IF_ERROR(finishFrame());
    FIG_RETURN_IF_ERROR(m_slots[0]->setLines(lines));
    return m_slots[1]->setLines(lines);
  }
  Status resize(int width, int height) override {
    FIG_RETURN_IF_ERROR(finishFrame());
    FIG_RETURN_IF_ERROR(m_slots[0]->resize(width, height));
    return m_slots[1]->resize(width, height);
  }

  Status drawFrame(const FrameDesc& frame, std::span<const DrawItem> draws) override {
    FIG_RETURN_IF_ERROR(submitFrame(frame, draws));
    return finishFrame();
  }
  Status submitFrame(const FrameDesc& frame, std::span<const DrawItem> draws) override {
    if (m_in_flight.size() == 2) FIG_RETURN_IF_ERROR(finishOldest());
    // The slots take turns, so the next one is not in flight (after the line above at most one is,
    // the one submitted last).
    const int slot = m_next;
    FIG_RETURN_IF_ERROR(m_slots[slot]->submitFrame(frame, draws));
    m_in_flight.push_back({slot, frame.readback, frame.readback_depth});
    m_next = 1 - slot;
    return Status::ok();
  }
  Status finishFrame() override {
    while (!m_in_flight.empty()) FIG_RETURN_IF_ERROR(finishOldest());
    return Status::ok();
  }
  bool frameInFlight() const override { return !m_in_flight.empty(); }
  Result<Rgba8Image> finishOldestFrame() override {
    if (m_in_flight.empty())
      return Status::invalidArgument("finishOldestFrame(): no frame is in flight");
    const Flight f = m_in_flight.front();
    FIG_RETURN_IF_ERROR(finishOldest());
    if (!f.readback) return Rgba8Image{};
    return m_slots[f.slot]->readback();
  }
  Result<Rgba8Image> readback() override {
    FIG_RETURN_IF_ERROR(finishFrame());
    if (m_image_slot < 0)
      return Status::invalidArgument("readback(): no frame rendered with readback yet");
    return m_slots[m_image_slot]->readback();
  }
  Result<DepthImage> readbackDepth() override {
    FIG_RETURN_IF_ERROR(finishFrame());
    if (m_depth_slot < 0)
      return Status::invalidArgument("readbackDepth(): no frame rendered with readback_depth yet");
    return m_slots[m_depth_slot]->readbackDepth();
  }
  FrameStats lastFrameStats() const override { return m_slots[m_finished_slot]->lastFrameStats(); }
  std::vector<std::string> validationMessages() const override {
    std::vector<std::string> out = m_slots[0]->validationMessages();
    for (std::string& m : m_slots[1]->validationMessages())
      out.push_back("[second slot] " + std::move(m));
    return out;
  }
  bool validationActive() const override {
    return m_slots[0]->validationActive() && m_slots[1]->validationActive();
  }
  void emitDebugMessage(const std::string& text) override { m_slots[0]->emitDebugMessage(text); }

 private:
  struct Flight {
    int slot = 0;
    bool readback = false, depth = false;
  };

  /// Finishes the oldest frame in flight; its slot's readback stays valid until the slot renders
  /// again, which is after the next submitFrame.
  Status finishOldest() {
    const Flight f = m_in_flight.front();
    m_in_flight.pop_front();  // a failed wait is reported once; the device is then lost anyway
    FIG_RETURN_IF_ERROR(m_slots[f.slot]->finishFrame());
    m_finished_slot = f.slot;
    if (f.readback) m_image_slot = f.slot;
    if (f.depth) m_depth_slot = f.slot;
    return Status::ok();
  }

  std::array<std::unique_ptr<Renderer>, 2> m_slots;
  std::deque<Flight> m_in_flight;  ///< oldest first, at most 2
  int m_next = 0;                  ///< slot of the next frame: the one not submitted last
  int m_finished_slot = 0;         ///< slot of the last finished frame (its statistics)
  int m_image_slot = -1;           ///< slot holding the last finished frame with readback
  int m_depth_slot = -1;           ///< ... with readback_depth
};

}  // namespace

std::unique_ptr<Renderer> makeTwoSlotRenderer(std::unique_ptr<Renderer> first,
                                              std::unique_ptr<Renderer> second) {
  return std::make_unique<TwoSlotRenderer>(std::move(first), std::move(second));
}

}  // namespace figurine::engine
