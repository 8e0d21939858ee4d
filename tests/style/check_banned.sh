#!/bin/sh
# check_banned.sh SRC: no sprintf, vsprintf, strcpy, strcat, atoi, gets in C
# sources (use snprintf, memcpy with lengths, strtol).
cd "$1" || exit 2
hits=$(grep -rnE '(^|[^a-z_])(sprintf|vsprintf|strcpy|strcat|atoi|gets)[[:space:]]*\(' \
       --include='*.c' --include='*.h' core server db tests 2>/dev/null | grep -v 'check_banned')
if [ -n "$hits" ]; then
  echo "banned functions used:"; echo "$hits"; exit 1
fi
echo "no banned functions"
