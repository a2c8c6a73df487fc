# expect: 3:11: expected a formula, found ';'
SYS: x;
SYSINIT: !;
