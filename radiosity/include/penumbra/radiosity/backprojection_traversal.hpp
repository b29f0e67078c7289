// Gigus–Canny–Seidel retrieval of every region's backprojection structure (work in progress).
#pragma once
