# expect: 3:11: expected '[]' to start a conjunct or ';' to end the
SYS: x;
SYSTRANS: x -> x';
