// Anchor translation unit so the library always has a source.
namespace figurine::cloth {
int moduleAnchor() { return 0; }
}  // namespace figurine::cloth
