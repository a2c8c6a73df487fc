# expect: 3:16: expected a formula, found ';'
SYS: x y;
SYSINIT: x <-> ;
