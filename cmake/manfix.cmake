# manfix.cmake — rename a help2man page made from `dilato CMD --help` to dilato-CMD
# (help2man names a page after the executable): its .TH title and its NAME line.
#   cmake -DPAGE=<page.1> -DCMD=<cmd> -P manfix.cmake
file(READ ${PAGE} text)
string(TOUPPER "dilato-${CMD}" title)
string(REGEX REPLACE "\n\\.TH DILATO " "\n.TH ${title} " text "${text}")
string(REGEX REPLACE "\ndilato \\\\- " "\ndilato-${CMD} \\\\- " text "${text}")
file(WRITE ${PAGE} "${text}")
