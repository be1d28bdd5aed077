#include "app/console/terminal.hpp"

#include <cstdlib>
#include <cstring>
#include <cwchar>
#include <string>

#include <langinfo.h>
// Functions, not macros: curses' clear(), erase(), timeout() … would rewrite member calls.
#define NCURSES_NOMACROS 1
#ifndef NCURSES_WIDECHAR
#define NCURSES_WIDECHAR 1
#endif
#include <ncursesw/curses.h>

namespace dorsa::app::console {
namespace {

constexpr Glyphs kUnicode{
    true,
    "\u2500",
    "\u2502",
    "\u25cf",
    {" ", "\u2581", "\u2582", "\u2583", "\u2584", "\u2585", "\u2586", "\u2587", "\u2588"},
    {"\u2022", "\u25aa", "\u25e6"},
    "\u2588",
    "\u2191\u2193"};
constexpr Glyphs kAscii{
    false,           "-", "|",      "*", {" ", ".", ".", "_", "_", "=", "=", "#", "#"},
    {"f", "s", "r"}, "#", "up/down"};

enum Pair : short { kTitle = 1, kKey, kSelected, kOk, kNear, kOver, kEmergency, kS1, kS2, kS3 };

bool utf8_locale() {
  const char* codeset = nl_langinfo(CODESET);
  return codeset != nullptr &&
         (std::strcmp(codeset, "UTF-8") == 0 || std::strcmp(codeset, "utf8") == 0);
}

}  // namespace

int columns_of(std::string_view text) {
  int n = 0;
  for (const char c : text)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
  return n;
}

Terminal::Terminal() {
  glyphs_ = utf8_locale() ? kUnicode : kAscii;
  ::set_escdelay(25);  // Esc is the emergency stop: it must not wait for an escape sequence
  ::initscr();
  ::raw();  // Ctrl-C and Ctrl-Z are keys here, not signals that would leave a therapy unattended
  ::noecho();
  ::keypad(stdscr, TRUE);
  ::curs_set(0);
  const char* no_colour = std::getenv("NO_COLOR");
  colour_ = ::has_colors() && (no_colour == nullptr || *no_colour == '\0');
  if (colour_) {
    ::start_color();
    ::use_default_colors();
    ::init_pair(kTitle, COLOR_BLACK, COLOR_CYAN);
    ::init_pair(kKey, COLOR_CYAN, -1);
    ::init_pair(kSelected, COLOR_BLACK, COLOR_WHITE);
    ::init_pair(kOk, COLOR_GREEN, -1);
    ::init_pair(kNear, COLOR_YELLOW, -1);
    ::init_pair(kOver, COLOR_RED, -1);
    ::init_pair(kEmergency, COLOR_WHITE, COLOR_RED);
    ::init_pair(kS1, COLOR_CYAN, -1);
    ::init_pair(kS2, COLOR_MAGENTA, -1);
    ::init_pair(kS3, COLOR_YELLOW, -1);
  }
}

Terminal::~Terminal() {
  ::endwin();
}

int Terminal::width() const {
  return COLS;
}
int Terminal::height() const {
  return LINES;
}

int Terminal::attributes(Style style) const {
  if (colour_) {
    switch (style) {
      case Style::normal:
        return A_NORMAL;
      case Style::dim:
        return A_DIM;
      case Style::title:
        return COLOR_PAIR(kTitle) | A_BOLD;
      case Style::key:
        return COLOR_PAIR(kKey) | A_BOLD;
      case Style::selected:
        return COLOR_PAIR(kSelected);
      case Style::ok:
        return COLOR_PAIR(kOk) | A_BOLD;
      case Style::near:
        return COLOR_PAIR(kNear) | A_BOLD;
      case Style::over:
        return COLOR_PAIR(kOver) | A_BOLD;
      case Style::emergency:
        return COLOR_PAIR(kEmergency) | A_BOLD;
      case Style::series1:
        return COLOR_PAIR(kS1);
      case Style::series2:
        return COLOR_PAIR(kS2);
      case Style::series3:
        return COLOR_PAIR(kS3);
    }
    return A_NORMAL;
  }
  // Monochrome: emphasis grows with the level.
  switch (style) {
    case Style::title:
    case Style::selected:
      return A_REVERSE;
    case Style::key:
    case Style::near:
      return A_BOLD;
    case Style::over:
      return A_BOLD | A_UNDERLINE;
    case Style::emergency:
      return A_REVERSE | A_BOLD;
    case Style::dim:
      return A_DIM;
    default:
      return A_NORMAL;
  }
}

void Terminal::blank() {
  ::erase();
}

int Terminal::put(int row, int column, std::string_view text, Style style, int max_columns) {
  if (row < 0 || row >= LINES || column >= COLS || column < 0) return 0;
  int room = COLS - column;
  if (max_columns >= 0 && max_columns < room) room = max_columns;
  if (room <= 0) return 0;
  std::wstring wide;
  wide.reserve(text.size());
  std::mbstate_t state{};
  for (std::size_t i = 0; i < text.size() && static_cast<int>(wide.size()) < room;) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte < 0x80) {
      wide.push_back(static_cast<wchar_t>(byte < 0x20 ? ' ' : byte));
      ++i;
      continue;
    }
    if (!glyphs_.unicode) {  // one '?' per non-ASCII code point
      wide.push_back(L'?');
      ++i;
      while (i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80)
        ++i;
      continue;
    }
    wchar_t wc = 0;
    const std::size_t n = std::mbrtowc(&wc, text.data() + i, text.size() - i, &state);
    if (n == 0 || n > text.size() - i) {
      wide.push_back(L'?');
      state = {};
      ++i;
      continue;
    }
    wide.push_back(wc);
    i += n;
  }
  const int attrs = attributes(style);
  ::attrset(attrs);
  ::mvaddnwstr(row, column, wide.c_str(), static_cast<int>(wide.size()));
  ::attrset(A_NORMAL);
  return static_cast<int>(wide.size());
}

void Terminal::fill(int row, int column, Style style) {
  if (row < 0 || row >= LINES || column >= COLS) return;
  put(row, column, std::string(static_cast<std::size_t>(COLS - column), ' '), style);
}

void Terminal::present() {
  ::refresh();
}

int Terminal::key(int timeout_ms) {
  ::timeout(timeout_ms);
  wint_t wc = 0;
  const int kind = ::get_wch(&wc);
  if (kind == ERR) return -1;
  if (kind == KEY_CODE_YES) return static_cast<int>(wc);  // a function key, KEY_RESIZE
  // Characters beyond Latin-1 would share codes with the function keys; no command uses them.
  return wc < 0x100 ? static_cast<int>(wc) : -1;
}

}  // namespace dorsa::app::console
