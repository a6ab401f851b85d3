// The toolkit's version: the git revision it was built from.
#pragma once

namespace mice {

/// Short git revision of the source tree at the last build, with "-dirty" when tracked
/// files had uncommitted changes ("unknown" outside git). Refreshed at every build in one
/// generated source file, so a new commit recompiles one file, not all.
const char* git_revision();

}  // namespace mice
