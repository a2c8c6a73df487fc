# expect: 2:1: expected a section header such as 'SYS:', found 'sys'
sys: x;
