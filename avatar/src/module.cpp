// Anchor translation unit so the library always has a source.
namespace figurine::avatar {
int moduleAnchor() { return 0; }
}  // namespace figurine::avatar
