// The drawing surface of the console: ncursesw with wide characters when the locale is UTF-8,
// plain ASCII otherwise; colour unless NO_COLOR is set or the terminal has none (then bold,
// reverse and underline carry the levels). Everything written is clipped to the screen.
#pragma once

#include <string>
#include <string_view>

namespace dorsa::app::console {

enum class Style {
  normal,
  dim,
  title,     ///< the title bar
  key,       ///< a key's name in a key line
  selected,  ///< the chosen line of a list
  ok,
  near,
  over,
  emergency,  ///< the emergency-stop reminder, always the loudest thing on screen
  series1,
  series2,
  series3,
};

struct Glyphs {
  bool unicode = false;
  const char* hline;
  const char* vline;
  const char* dot;        ///< a state marker
  const char* blocks[9];  ///< column fill in eighths, blocks[0] empty … blocks[8] full
  const char* plot[3];    ///< the marks of line plots' three series
  const char* bar;        ///< one cell of a bar
  const char* up_down;
};

class Terminal {
 public:
  /// Starts ncurses on the process's terminal. The locale must be set (setlocale) before.
  Terminal();
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  int width() const;
  int height() const;
  const Glyphs& glyphs() const { return glyphs_; }
  bool colour() const { return colour_; }

  void blank();  ///< (not clear(): curses defines that as a macro)
  /// Writes text at (row, column), clipped to `max_columns` (and the screen); returns the
  /// columns written. Without UTF-8, anything outside ASCII shows as '?'.
  int put(int row, int column, std::string_view text, Style style = Style::normal,
          int max_columns = -1);
  /// Fills a row from `column` to the right edge with spaces in `style`.
  void fill(int row, int column, Style style);
  void present();

  /// The next key (ncurses key code or a character), or -1 after `timeout_ms` (0: don't wait).
  /// KEY_RESIZE comes after a resize.
  int key(int timeout_ms);

 private:
  int attributes(Style style) const;
  Glyphs glyphs_{};
  bool colour_ = false;
};

/// Display columns of UTF-8 text (each code point one column: the console writes no wide ones).
int columns_of(std::string_view text);

}  // namespace dorsa::app::console
