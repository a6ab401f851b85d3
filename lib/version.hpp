// The toolkit's version and the git revision it was configured from.
#pragma once

namespace mice {

/// Short git revision recorded when CMake configured the build ("unknown" outside git).
/// Kept in one generated source file, so a new commit recompiles one file, not all.
const char* git_revision();

}  // namespace mice
