#pragma once

namespace geo {

/// `git describe --always --dirty` of the tree this binary was built from ("unknown" outside git).
const char* code_version();

}  // namespace geo
