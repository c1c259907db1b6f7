// Anchor translation unit so the library always has a source.
namespace figurine::garment {
int moduleAnchor() { return 0; }
}  // namespace figurine::garment
