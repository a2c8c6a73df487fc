# expect: 3:10: found '2' (as in gr1c, a comparison names the variable first
SYS: y [0,3];
SYSINIT: 2 = y;
