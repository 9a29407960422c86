#include <cstdio>
int main() { std::puts("ppi"); }
