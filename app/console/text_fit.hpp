// Fitting text the console did not write (paths, a device's error, diagnostics) into a width of
// the screen: cut where a cut loses least, wrap at spaces. UTF-8 throughout; one column a code
// point, as columns_of counts them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dorsa::app::console {

/// `text` if it fits in `columns`, else its end behind `ellipsis` ("…" or "..."): the end of a
/// path names the file or device.
std::string keep_end(std::string_view text, int columns, std::string_view ellipsis);

/// Lines of at most `columns`, broken at spaces; a word longer than a line is broken inside.
/// Each line of `text` (newline-separated) starts a new line; empty lines are kept.
std::vector<std::string> wrap(std::string_view text, int columns);

}  // namespace dorsa::app::console
