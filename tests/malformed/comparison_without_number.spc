# expect: 3:14: expected a number, found ';'
SYS: y [0,3];
SYSINIT: y = ;
